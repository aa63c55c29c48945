"""Every example scene loads and steps; the gallery's scenes do what they are for (the cheap
part of their targets; tools/targets.py prints the full ones)."""

from pathlib import Path

import numpy as np
import pytest

from pywgsmoke import Simulation, scenefile
from pywgsmoke.bench.plume import rms_radius

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.toml"))


def test_the_gallery_is_there():
    names = {p.stem for p in EXAMPLES}
    assert {"explosion", "fog", "campfire", "steam", "chimney", "windy", "report"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_loads_and_steps(device, path):
    config = scenefile.load(path)
    sim = Simulation(config.sim, device=device)
    sim.advance(0.05)
    s = sim.read_particles()
    for name in ("position", "velocity", "density", "temperature", "smoke"):
        assert np.isfinite(getattr(s, name)).all(), name
    bursts_later = all(e.rate == 0 for e in config.sim.emitter_list)
    assert (len(s) == 0) == bursts_later, len(s)


@pytest.mark.slow
def test_explosion_bursts_and_spreads(device):
    config = scenefile.load(EXAMPLES[[p.stem for p in EXAMPLES].index("explosion")])
    burst = config.sim.emitters[0].bursts[0][0]
    sim = Simulation(config.sim, device=device)
    sim.advance(burst + 0.1)
    early = sim.read_particles()
    sim.advance(0.1)
    assert len(sim.read_particles()) >= 20_000  # within 0.2 s of the burst
    sim.advance(0.8)
    late = sim.read_particles()
    assert rms_radius(late.position) >= 3.0 * rms_radius(early.position)
    assert late.position[:, 1].mean() > early.position[:, 1].mean()  # the hot cloud rises
    assert int(sim.read_counters()["dropped"]) == 0


@pytest.mark.slow
def test_fog_stays_low_and_spreads_as_a_thin_layer(device):
    config = scenefile.load(EXAMPLES[[p.stem for p in EXAMPLES].index("fog")])
    sim = Simulation(config.sim, device=device)
    sim.advance(4.0)
    s = sim.read_particles()
    assert len(s) > 3000
    assert np.mean(s.position[:, 1] < 0.35) >= 0.9
    xz = s.position[:, [0, 2]]
    assert (np.percentile(xz, 95, axis=0) - np.percentile(xz, 5, axis=0)).max() >= 1.0
    # Drawn as ground fog: seen from the side, at least 90 % of its optical depth lies below
    # 0.25 m (0.907 measured); from its camera, nowhere more than 0.6 opaque (0.48).
    from pywgsmoke.render import Renderer
    from pywgsmoke.render.camera import OrbitCamera
    from pywgsmoke.render.frame import world_to_pixel

    renderer = Renderer(device, (480, 270), config.scene, config.render)
    renderer.render(sim, config.camera)
    assert 0.05 < renderer.matte().max() <= 0.6
    side = OrbitCamera(target=(0.0, 0.25, 0.0), yaw=0.0, pitch=0.0, distance=30.0, fov=6.0)
    renderer.render(sim, side)
    tau = -np.log1p(-np.clip(renderer.matte().astype(np.float64), 0.0, 0.9999)).sum(axis=1)
    row = world_to_pixel(side, (480, 270), (0.0, 0.25, 0.0))[1]
    assert tau[int(round(row)):].sum() >= 0.9 * tau.sum()


@pytest.mark.slow
def test_inversion_levels_the_plume_into_a_layer(device):
    config = scenefile.load(EXAMPLES[[p.stem for p in EXAMPLES].index("inversion")])
    p = config.sim
    sim = Simulation(p, device=device)
    sim.advance(5.0)
    s = sim.read_particles()
    y = s.position[:, 1]
    # The smoke reaches the inversion about 40 K over the ground air: it is as warm as the air
    # aloft 0.2 m above the inversion's base (y* = height + T' / lapse). None gets far above
    # that, and most of the smoke (the rest is the rising column) lies in the layer, spread.
    assert np.percentile(y, 99) < p.inversion_height + 0.6
    layer = (y > p.inversion_height - 0.1) & (y < p.inversion_height + 0.5)
    assert layer.mean() >= 0.5
    xz = s.position[layer][:, [0, 2]]
    assert (np.percentile(xz, 95, axis=0) - np.percentile(xz, 5, axis=0)).min() >= 0.8
