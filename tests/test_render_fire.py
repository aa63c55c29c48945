"""The fire as light (RenderParams.fire_light): the GPU's reduction of the glowing particles to
a few point lights against a float64 reference, the ground it lights against the Lambert
term, the smoke it lights (and the glow it does not), that it follows the simulation, and the
examples' figures: the campfire's and the explosion's ground."""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from example_scenes import simulated
from pyglm import glm

from pywgsmoke.render import ParticleSet, Renderer, RenderParams
from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.frame import FIRE_LIGHT, MAX_FIRE_LIGHTS, world_to_pixel
from pywgsmoke.render.particles import ParticleSetParams
from pywgsmoke.render.readback import read_texture
from pywgsmoke.render.scene import Scene
from pywgsmoke.sim.params import MATERIALS
from pywgsmoke.sim.world import World

FIRE = MATERIALS.index("fire")
#: No fades, growth or lone fade, no smoke volume (every particle's light gets out): the
#: reduction's inputs as plain as the reference's.
PARAMS = RenderParams(slices=8, shafts="off", sprite_growth=0.0, fade_in=0.0, lone_fade=0.0,
                      ambient_occlusion=False, fire_light=1.5)
SCENE = Scene.default()
WORLD = World(box_min=(-2.0, 0.0, -2.0), box_max=(2.0, 3.0, 2.0), walls="floor", spheres=())
CAMERA = OrbitCamera(target=(0.0, 0.4, 0.0), yaw=0.0, pitch=35.0, distance=3.0)
SIZE = (320, 180)


@dataclasses.dataclass(frozen=True)
class FireParams(ParticleSetParams):
    """A particle set's params with fire emitters (for the anchors)."""
    emitter_list: tuple = ()


def fires(device, positions, temperatures, anchors=None, **kw):
    n = len(positions)
    src = ParticleSet(device, positions, materials=[FIRE] * n, temperatures=temperatures,
                      world=WORLD, **kw)
    if anchors is not None:
        src.params = FireParams(emitter_list=tuple(
            SimpleNamespace(material="fire", position=a) for a in anchors))
    return src


def lights_of(renderer) -> np.ndarray:
    raw = renderer.device.queue.read_buffer(renderer.fire.lights)
    return np.frombuffer(raw, FIRE_LIGHT.dtype, MAX_FIRE_LIGHTS)


def reference_lights(positions, temperatures, anchors, params=PARAMS, scene=SCENE, h=0.06):
    """fire_light.wgsl in float64: per anchor, the glow's centre, spread and intensity."""
    positions = np.asarray(positions, np.float64)
    heat = np.clip(np.asarray(temperatures, np.float64) / params.fire_temperature, 0.0, 1.5)
    colour = np.stack([np.clip(2.0 * heat, 0.0, 1.0),
                       0.7 * np.clip((heat - 0.25) / 0.75, 0.0, 1.0) ** 1.5,
                       0.3 * np.clip((heat - 0.5) / 0.5, 0.0, 1.0) ** 2], -1)
    emission = colour * (params.fire_brightness * scene.sun_intensity * heat ** 4)[:, None]
    soot, hot = 2.5, 0.6  # frame.MATERIAL_EXTINCTION's soot, FIRE_EXTINCTION
    extinction = soot + (hot - soot) * np.clip(heat * 1.5, 0.0, 1.0)
    tau = params.extinction * extinction
    radius = params.sprite_size * h
    area = math.pi * radius ** 2 / 3.0 * (1.0 - np.exp(-tau))
    lum = emission @ np.array([0.2126, 0.7152, 0.0722])
    anchors = np.asarray(anchors, np.float64)
    nearest = np.argmin(((positions[:, None] - anchors[None]) ** 2).sum(-1), axis=1)
    out = []
    for k, anchor in enumerate(anchors):
        mine = (nearest == k) & (lum > 0)
        x = positions[mine] - anchor
        w = (lum * area)[mine]
        mean = (w[:, None] * x).sum(0) / w.sum()
        spread = math.sqrt(max((w * (x ** 2).sum(-1)).sum() / w.sum() - mean @ mean, 0.0))
        held = min(1.0, math.pi * 4.0 * spread ** 2 / area[mine].sum())
        intensity = (emission[mine] * area[mine, None]).sum(0) * held * params.fire_light
        out.append((anchor + mean, spread, intensity))
    return out


def test_the_glow_is_reduced_to_a_light_per_fire_as_its_float64_reference(device):
    rng = np.random.default_rng(5)
    left = rng.normal((-0.8, 0.3, 0.0), 0.12, (300, 3))
    right = rng.normal((0.9, 0.4, 0.2), 0.2, (500, 3))
    positions = np.concatenate([left, right])
    temperatures = rng.uniform(20.0, 260.0, len(positions))
    anchors = [(-0.8, 0.05, 0.0), (0.9, 0.05, 0.2)]
    src = fires(device, positions, temperatures, anchors)
    renderer = Renderer(device, SIZE, SCENE, PARAMS)
    renderer.render(src, CAMERA)
    got = lights_of(renderer)
    for k, (position, spread, intensity) in enumerate(
            reference_lights(positions.astype(np.float32), temperatures.astype(np.float32),
                             anchors)):
        np.testing.assert_allclose(got["position"][k], position, atol=1e-4)
        np.testing.assert_allclose(got["spread"][k], spread, rtol=1e-3)
        np.testing.assert_allclose(got["intensity"][k], intensity, rtol=1e-3)
        assert got["power"][k] > 0
    assert not got["power"][2:].any()  # two fires, two lights
    # Off, or with no fire in the source: no light.
    renderer = Renderer(device, SIZE, SCENE, PARAMS.replace(fire_light=0.0))
    renderer.render(src, CAMERA)
    assert not lights_of(renderer)["power"].any()


def ground_points(camera, size) -> np.ndarray:
    """The world point (float64, m) on the ground y = 0 at each pixel's centre (NaN above the
    horizon)."""
    width, height = size
    inv = np.array(glm.inverse(camera.view_projection(width / height)).to_list(), np.float64).T
    xs = (np.arange(width) + 0.5) / width * 2.0 - 1.0
    ys = 1.0 - (np.arange(height) + 0.5) / height * 2.0
    ndc = np.stack(np.broadcast_arrays(xs[None, :], ys[:, None], 0.0, 1.0), -1)
    near = ndc @ inv.T
    ndc[..., 2] = 1.0
    far = ndc @ inv.T
    near, far = near[..., :3] / near[..., 3:], far[..., :3] / far[..., 3:]
    t = -near[..., 1] / (far[..., 1] - near[..., 1])
    t = np.where((t > 0) & (t < 1), t, np.nan)
    return near + (far - near) * t[..., None]


def test_the_fire_lights_the_ground_as_a_lambert_surface(device):
    rng = np.random.default_rng(2)
    positions = rng.normal((0.0, 0.35, 0.0), 0.1, (400, 3))
    src = fires(device, positions, rng.uniform(100.0, 220.0, 400), [(0.0, 0.05, 0.0)])
    colour = {}
    for k in (0.0, PARAMS.fire_light):
        renderer = Renderer(device, SIZE, SCENE, PARAMS.replace(scene_antialias=False,
                                                                fire_light=k))
        renderer.render(src, CAMERA)
        colour[k] = read_texture(device, renderer.graph.scene_color.texture)[..., :3]
        lights = lights_of(renderer)
    ground = ground_points(CAMERA, SIZE)
    d = np.linalg.norm(ground - np.array([0.0, 0.0, 0.0]), axis=-1)
    ring = (d > 0.6) & (d < 1.5)  # clear of the fire's own shadow and glow
    light = lights[0]
    to = light["position"].astype(np.float64) - ground
    d2 = (to ** 2).sum(-1)
    cosine = np.maximum(to[..., 1] / np.sqrt(d2), 0.0)
    irradiance = light["intensity"][None, None, :] * (cosine / (d2 + light["spread"] ** 2
                                                                + 1e-4))[..., None]
    expected = np.asarray(SCENE.ground_color) * irradiance
    added = colour[PARAMS.fire_light] - colour[0.0]
    err = np.abs(added - expected)[ring]
    assert ring.sum() > 500
    assert err.max() < 0.01 + 0.02 * expected[ring].max(), (err.max(), expected[ring].max())
    assert added[ring].mean() > 0.05  # in reach of the sunlit ground's 0.6


def test_the_fire_lights_the_smoke_around_it_and_not_its_own_glow(device):
    rng = np.random.default_rng(4)
    glow = rng.normal((0.0, 0.3, 0.0), 0.08, (200, 3))
    soot = np.array([[0.45, 0.4, 0.0]])  # outside the glow's spread, cold
    positions = np.concatenate([glow, soot])
    temperatures = np.concatenate([rng.uniform(150.0, 220.0, 200), [0.0]])
    src = fires(device, positions, temperatures, [(0.0, 0.05, 0.0)])
    camera = OrbitCamera(target=(0.2, 0.35, 0.0), yaw=0.0, pitch=0.0, distance=1.5)
    eye = {}
    for k in (0.0, 1.5):
        renderer = Renderer(device, SIZE, SCENE, PARAMS.replace(fire_light=k, eye_scale=1.0,
                                                                fine_edge=False))
        renderer.render(src, camera)
        eye[k] = read_texture(device, renderer.graph.eye_buffer.texture)
    x, y, _ = world_to_pixel(camera, SIZE, soot[0])
    patch = np.s_[int(y) - 2:int(y) + 3, int(x) - 2:int(x) + 3]
    assert eye[1.5][patch][..., 0].mean() > 1.5 * eye[0.0][patch][..., 0].mean()
    x, y, _ = world_to_pixel(camera, SIZE, (0.0, 0.3, 0.0))
    patch = np.s_[int(y) - 2:int(y) + 3, int(x) - 2:int(x) + 3]
    assert eye[1.5][patch][..., 0].mean() < 1.03 * eye[0.0][patch][..., 0].mean()


@pytest.mark.slow
def test_the_campfires_light_flickers_and_lights_its_ground(device):
    config, sim = simulated(device, "campfire", 4.0)
    renderer = Renderer(device, (160, 90), config.scene, config.render)
    powers = []
    for _ in range(5):
        renderer.render(sim, config.camera)
        powers.append(float(lights_of(renderer)["power"][0]))
        sim.advance(1.0 / 30.0)
    powers = np.array(powers)
    # It follows the flame: it changes from frame to frame, and not by much.
    steps = np.abs(np.diff(powers)) / powers.mean()
    assert steps.min() > 1e-4 and steps.max() < 0.3, steps
    # The ground within 0.5 m of its base: 1.36 times as bright as without it (at 4 s).
    assert _ground_gain(device, sim, config, (-0.2, 0.0, 0.0), 0.1, 0.5) >= 1.2


@pytest.mark.slow
def test_the_explosion_lights_the_ground_beside_it(device):
    config, sim = simulated(device, "explosion", 0.8)
    # 0.3 s after the burst the ball is 1.2 m across: the ground within 1 m of its edge.
    assert _ground_gain(device, sim, config, (0.0, 0.0, 0.0), 1.2, 2.2) >= 1.15


def _ground_gain(device, sim, config, base, inner, outer) -> float:
    """The mean luma of the ground inner..outer m from ``base`` not behind smoke, with the fire
    light over without it."""
    size = (480, 270)
    frames = {}
    for k in (0.0, config.render.fire_light):
        renderer = Renderer(device, size, config.scene, config.render.replace(fire_light=k))
        img = renderer.render(sim, config.camera)[..., :3].astype(np.float64)
        frames[k] = (img @ np.array([0.2126, 0.7152, 0.0722]), renderer.matte())
    ground = ground_points(config.camera, size)
    d = np.hypot(ground[..., 0] - base[0], ground[..., 2] - base[2])
    ring = (d > inner) & (d < outer) & (frames[0.0][1] < 0.05)
    assert ring.sum() > 50
    return float(frames[config.render.fire_light][0][ring].mean() / frames[0.0][0][ring].mean())


def _outline_radii(matte: np.ndarray, rays: int = 72) -> np.ndarray:
    """The distance (px) from the centroid of the matte's coverage above 0.5 to its edge,
    along ``rays`` directions."""
    ys, xs = np.nonzero(matte > 0.5)
    cy, cx = ys.mean(), xs.mean()
    h, w = matte.shape
    out = []
    for a in np.linspace(0.0, 2.0 * np.pi, rays, endpoint=False):
        r = 0
        for step in range(1, max(h, w)):
            y, x = int(cy + step * np.sin(a)), int(cx + step * np.cos(a))
            if not (0 <= y < h and 0 <= x < w) or matte[y, x] < 0.5:
                break
            r = step
        out.append(r)
    return np.array(out, np.float64)


@pytest.mark.slow
def test_the_explosion_bulges_in_lobes_and_burns_orange(device):
    config, sim = simulated(device, "explosion", 0.8)  # 0.3 s after the burst
    renderer = Renderer(device, (480, 270), config.scene, config.render)
    renderer.render(sim, config.camera)
    radii = _outline_radii(renderer.matte())
    # Not a ball: its outline's radius varies by 0.22 of its mean (a ball's: 0.06-0.09).
    assert radii.std() / radii.mean() > 0.2
    sim.advance(1.0 - sim.time)
    img = renderer.render(sim, config.camera)[..., :3].astype(np.float64)
    inside = renderer.matte() > 0.3
    top, low = img.max(-1), img.min(-1)
    saturation = (top - low) / np.maximum(top, 1.0)
    # Fire, not cream: orange and red (0.59 measured at 1.0 s; 0.35 at 0.6 s, white-hot).
    assert np.median(saturation[inside]) > 0.45
