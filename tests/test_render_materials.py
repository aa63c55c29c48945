"""Materials per particle (RenderParams.materials): white steam, dark soot of high extinction,
fire that glows while hot; the campfire example goes from flame at the base to soot above."""

from pathlib import Path

import numpy as np
import pytest
from test_render_look import FACE_ON, OPEN_AIR, PLAIN, draw, luma

from pywgsmoke import Simulation, scenefile
from pywgsmoke.render import ParticleSet
from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.frame import world_to_pixel
from pywgsmoke.sim.params import MATERIALS

SMOKE, STEAM, SOOT, FIRE = (MATERIALS.index(m) for m in ("smoke", "steam", "soot", "fire"))


def cloud(device, material, temperature=0.0, n=400, seed=3):
    rng = np.random.default_rng(seed)
    pos = np.array([0.0, 1.0, 0.0]) + rng.normal(size=(n, 3)) * 0.06
    return ParticleSet(device, pos, lifetime=10.0, materials=np.full(n, material),
                       temperatures=np.full(n, temperature))


def centre_luma(device, source, params=PLAIN):
    img, _ = draw(device, source, FACE_ON, OPEN_AIR, params)
    h, w = img.shape[:2]
    return luma(img)[h // 2 - 4:h // 2 + 4, w // 2 - 4:w // 2 + 4].mean(), img


def test_soot_is_darker_than_smoke_and_steam_lighter(device):
    smoke, _ = centre_luma(device, cloud(device, SMOKE))
    steam, _ = centre_luma(device, cloud(device, STEAM))
    soot, _ = centre_luma(device, cloud(device, SOOT))
    assert soot < smoke - 40 and steam > smoke, (soot, smoke, steam)


def test_materials_off_draws_every_particle_as_smoke(device):
    params = PLAIN.replace(materials=False)
    smoke, a = centre_luma(device, cloud(device, SMOKE), params)
    soot, b = centre_luma(device, cloud(device, SOOT), params)
    np.testing.assert_array_equal(a, b)


@pytest.mark.slow
def test_hot_fire_glows_and_cools_into_soot(device):
    hot, img = centre_luma(device, cloud(device, FIRE, temperature=150.0))
    warm, _ = centre_luma(device, cloud(device, FIRE, temperature=60.0))
    cold, _ = centre_luma(device, cloud(device, FIRE, temperature=0.0))
    soot, _ = centre_luma(device, cloud(device, SOOT))
    assert hot > warm + 20 and warm > cold
    assert abs(cold - soot) < 1.0  # cooled fire is soot
    h, w = img.shape[:2]
    r, g, b = img[h // 2 - 4:h // 2 + 4, w // 2 - 4:w // 2 + 4, :3].reshape(-1, 3).mean(0)
    assert r > g > b  # a flame's colour: red over green over blue


@pytest.mark.slow
def test_the_campfire_burns_at_its_base_and_smokes_dark_above(device):
    config = scenefile.load(Path(__file__).resolve().parents[1] / "examples" / "campfire.toml")
    sim = Simulation(config.sim.replace(max_particles=8192), device=device)
    sim.advance(2.5)
    s = sim.read_particles()
    assert (s.material == FIRE).all() and len(s) > 2000
    params = config.render.replace(slices=24)
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=5.0, distance=4.0)
    size = (160, 120)

    def image(materials):
        source = ParticleSet(device, s.position, s.lifetime, lifetime=config.sim.lifetime,
                             smoothing_radius=sim.params.smoothing_radius, ages=s.age,
                             velocities=s.velocity, smoke=s.smoke, materials=materials,
                             temperatures=s.temperature)
        img, _ = draw(device, source, camera, config.scene, params, size)
        return luma(img)

    fire = image(s.material)
    steam = image(np.full(len(s), STEAM))
    emitter = config.sim.emitters[0].position

    def around(img, y):
        u, v, _ = world_to_pixel(camera, size, (emitter[0], y, emitter[2]))
        return img[int(v) - 3:int(v) + 4, int(u) - 3:int(u) + 4].mean()

    base, top = around(fire, 0.25), around(fire, 1.7)
    assert base > top + 30, (base, top)  # flames at the base, soot above
    # The soot darker than steam as dense: 8 against 38 measured (dense steam is grey itself
    # under the default look's self-shadow, the campfire's sun low behind it).
    assert around(steam, 1.7) > 3.0 * top and around(steam, 1.7) > top + 20
