"""Renderer pieces without drawing: struct layouts, the half vector, the slice ranges, params,
the scene, and the GPU sort / slice-argument passes compared with numpy."""

import math
import re

import numpy as np
import pytest
from pyglm import glm

from pywgsmoke import gpu
from pywgsmoke.render import ParticleSet, Renderer, RenderParams
from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.frame import (
    FRAME,
    GPU_WRITTEN,
    REFERENCE_PARTICLE,
    FrameState,
    half_angle,
    light_matrices,
    particle_opacity,
    sun_screen,
)
from pywgsmoke.render.scene import Scene
from pywgsmoke.sim.params import GPU_RESOLUTION, SimParams
from pywgsmoke.sim.world import World


def test_generated_frame_block_compiles(device):
    # Every render shader includes it through render/frame.wgsl; one module is enough here.
    gpu.shader_module(device, "render/shadow.wgsl")
    assert "struct Frame {" in gpu.load_source("render/frame.wgsl").code


def _frame_fields_read_by_shaders() -> set[str]:
    code = "".join(p.read_text() for p in (gpu.shader_dir() / "render").glob("*.wgsl"))
    return set(re.findall(r"\b(?:frame|switches)\.([a-z_]+)\b", code))


def test_every_frame_field_is_read_by_a_shader():
    assert set(FRAME.dtype.names) <= _frame_fields_read_by_shaders()


def test_every_frame_field_is_written_by_frame_state():
    # Each field is filled with a value that cannot be the dtype's zero: a field the frame
    # state leaves at 0 is one it forgot (the spheres: the scene has some).
    state = FrameState()
    params = RenderParams(haze=0.1, haze_g=0.2, fade_in=0.5, noise_erosion=0.3, shutter=0.01,
                          light_blur=1.0, phase_back_g=-0.3, phase_back=0.2)
    state.set_scene(Scene.default(), World.default(), params, 0.06)
    state.set_view(OrbitCamera(), (64, 36), 128)
    state.set_source(100, 10.0, 0.5, time=0.3)
    state.set_fires([(0.0, 0.1, 0.0)], 1.0)
    # The fire's lights are the GPU's to write (copied in each frame), not the frame state's.
    forgotten = [name for name in FRAME.dtype.names
                 if not any(state.record[name].tobytes()) and name not in GPU_WRITTEN]
    assert forgotten == []
    assert set(GPU_WRITTEN) <= set(FRAME.dtype.names)


def test_the_reference_particle_is_the_default_and_the_reports():
    p, report = SimParams(), SimParams.report_model()
    for q in (p, report):
        assert (q.particle_mass, q.rest_density, q.smoothing_radius) == REFERENCE_PARTICLE
        assert particle_opacity(q.particle_mass, q.rest_density, q.smoothing_radius) == 1.0
    for r in (0.5, 1.5, GPU_RESOLUTION, 4.0):
        q = p.replace(resolution=r).resolved("CPU")
        assert math.isclose(particle_opacity(q.particle_mass, q.rest_density,
                                             q.smoothing_radius), 1.0 / r, rel_tol=1e-12)


def test_a_sources_particles_carry_their_share_of_the_opacity(device):
    from pywgsmoke.render.renderer import _check_source

    src = ParticleSet(device, np.zeros((4, 3)))
    assert _check_source(device, src)[4] == 1.0  # no rest density: sprite_alpha as it is
    src.params = SimParams(resolution=1.5).resolved("CPU")  # a Simulation's, at 1.5
    capacity, lifetime, _, alone, opacity = _check_source(device, src)
    assert math.isclose(opacity, 1.0 / 1.5, rel_tol=1e-12)
    state = FrameState()
    state.set_source(capacity, lifetime, alone, opacity)
    assert state.record["particle_opacity"] == np.float32(opacity)


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("seed", range(5))
def test_half_vector_orders_slices_along_the_light(seed):
    rng = np.random.default_rng(seed)
    for _ in range(200):
        view, light = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
        s, front_to_back = half_angle(view, light)
        s = np.array(s)
        assert np.linalg.norm(s) == pytest.approx(1.0, abs=1e-5)
        # Ascending dot(p, s) is the order in which the sun's light meets the slices.
        assert s @ -light > 0.0
        # Front to back exactly when the viewer looks the way the light travels; the slices then
        # move away from the eye, otherwise toward it.
        assert front_to_back == (view @ light <= 0.0)
        assert (s @ view > 0.0) == front_to_back
        # Halfway: the slice axis makes the same angle with the light and the (signed) view.
        signed_view = view if front_to_back else -view
        assert s @ signed_view == pytest.approx(s @ -light, abs=1e-4)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_half_vector_with_light_exactly_along_the_view(sign):
    view = _unit((0.3, -0.2, -1.0))
    s, front_to_back = half_angle(view, sign * view)
    assert all(math.isfinite(c) for c in s)
    assert np.array(s) @ (-sign * view) == pytest.approx(1.0, abs=1e-5)
    assert front_to_back == (sign < 0)


def _slice_ranges(n, slices):
    start = [s * (n // slices) + (s * (n % slices)) // slices for s in range(slices + 1)]
    return list(zip(start[:-1], start[1:]))


@pytest.mark.parametrize("n", [0, 1, 5, 31, 32, 33, 1000, 50_001])
@pytest.mark.parametrize("slices", [1, 7, 32, 64, 512])
def test_slice_ranges_cover_every_particle(n, slices):
    ranges = _slice_ranges(n, slices)
    assert ranges[0][0] == 0 and ranges[-1][1] == n
    assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))
    sizes = [b - a for a, b in ranges]
    assert max(sizes) - min(sizes) <= 1  # the remainder is spread, not dropped


def test_light_frustum_contains_the_box():
    scene, world = Scene.default(), World.default()
    lvp, right, up = light_matrices(scene, world, 0.1)
    lo, hi = world.box_min, world.box_max
    for x in (lo[0], hi[0]):
        for y in (lo[1], hi[1]):
            for z in (lo[2], hi[2]):
                c = lvp * glm.vec4(x, y, z, 1.0)
                assert -1.0 < c.x < 1.0 and -1.0 < c.y < 1.0 and 0.0 < c.z < 1.0
    # Nearer the sun = smaller light depth.
    centre = glm.vec3(0.0, 0.75, 0.0)
    toward_sun = centre + glm.vec3(*scene.light_direction) * 0.3
    assert (lvp * glm.vec4(toward_sun, 1.0)).z < (lvp * glm.vec4(centre, 1.0)).z
    assert abs(glm.dot(right, glm.vec3(*scene.light_direction))) < 1e-6


def test_sun_screen_position_and_visibility():
    from pywgsmoke.render.camera import OrbitCamera

    cam = OrbitCamera(target=(0, 0, 0), yaw=0.0, pitch=0.0)  # looking along -Z
    vp = cam.view_projection(16 / 9)
    u, v, vis = sun_screen(vp, (0.0, 0.0, -1.0), cam.forward)
    assert (u, v, vis) == pytest.approx((0.5, 0.5, 1.0), abs=1e-5)
    u, v, vis = sun_screen(vp, _unit((0.0, 0.2, -1.0)), cam.forward)
    assert v < 0.5  # higher in the sky = nearer the top (+Y down)
    assert sun_screen(vp, (0.0, 0.0, 1.0), cam.forward)[2] == 0.0  # behind the viewer


@pytest.mark.parametrize(
    "field, value",
    [("slices", 0), ("slices", 513), ("slices", 2.5), ("sprite_alpha", 1.5),
     ("shadow_alpha", math.nan), ("color_attenuation", (0.5, 2.0, 0.1)),
     ("shaft_samples", 0), ("light_buffer_size", 8), ("exposure", -1.0)],
)
def test_render_params_validation_names_field_value_and_range(field, value):
    with pytest.raises(ValueError) as info:
        RenderParams(**{field: value})
    text = str(info.value)
    assert text.startswith(field) and ("allowed range [" in text or "must be" in text)


def test_render_params_defaults_are_valid():
    p = RenderParams()
    assert 1 <= p.slices <= 512 and p.replace(slices=64).slices == 64


@pytest.mark.parametrize(
    "change",
    [{"light_direction": (0.0, 0.0, 0.0)}, {"light_direction": (math.nan, 1.0, 0.0)},
     {"light_color": (1.2, 1.0, 1.0)}, {"ambient": -0.5}],
)
def test_bad_scene_is_value_error(change):
    (name, _), = change.items()
    with pytest.raises(ValueError, match=f"^{name}"):
        Scene.default().replace(**change)


@pytest.mark.parametrize(
    "change",
    [{"box_min": (1.0, 0.0, 0.0), "box_max": (0.0, 1.0, 1.0)},
     {"spheres": (((0.0, 0.0, 0.0), -1.0),)}, {"spheres": ((0.0, 0.0),)}],
)
def test_bad_world_is_value_error(change):
    with pytest.raises(ValueError, match=f"^{next(iter(change))}"):
        World.default().replace(**change)


def test_the_default_world_is_the_simulations():
    from pywgsmoke.sim.params import SimParams

    sim, world = SimParams(), World.default()
    assert world.spheres == sim.spheres and world.walls == sim.walls
    assert world.release_max == sim.release_max
    assert (world.box_min, world.box_max) == (sim.domain_min, sim.domain_max)
    assert Scene.default().light_direction[1] > 0  # above the horizon
    moved = (((0.0, 1.0, 0.0), 0.2),)
    assert World.of(sim, moved).spheres == moved


# --------------------------------------------------------------------------------------------
# The sort pass and the slice arguments on the GPU


def _readback(device, buf, dtype, count):
    return gpu.download(device, buf, dtype, count)


@pytest.mark.parametrize("n_alive, slices", [(0, 8), (1, 8), (37, 8), (1000, 7), (4099, 32)])
def test_gpu_sort_and_slice_args(device, n_alive, slices):
    rng = np.random.default_rng(n_alive)
    capacity = n_alive * 2 + 3
    pos = rng.uniform(-0.5, 0.5, size=(capacity, 3)) + (0.0, 0.7, 0.0)
    life = np.zeros(capacity, np.float32)
    alive = rng.choice(capacity, n_alive, replace=False)  # dead slots anywhere in the pool
    life[alive] = rng.uniform(0.5, 10.0, n_alive)
    life[np.setdiff1d(np.arange(capacity), alive)[:2]] = -1.0  # negative: dead too
    source = ParticleSet(device, pos, life)
    from pywgsmoke.render.camera import OrbitCamera

    renderer = Renderer(device, (32, 18), None, RenderParams(slices=slices))
    renderer.render(source, OrbitCamera())
    sort = renderer._sorts[capacity]
    count = int(_readback(device, sort.counter, np.uint32, 1)[0])
    assert count == n_alive
    slots = _readback(device, sort.values, np.uint32, capacity)[:count]
    assert sorted(slots.tolist()) == sorted(alive.tolist())
    half = np.array(renderer.frame.half_vector, np.float32)
    depth = pos[slots].astype(np.float32) @ half
    assert np.all(np.diff(depth) >= -1e-6)  # ascending along the half vector
    args = _readback(device, sort.draw_args, np.uint32, 4 * slices).reshape(slices, 4)
    assert np.all(args[:, 1] == 1) and np.all(args[:, 3] == 0)
    starts, counts = args[:, 2] // 6, args[:, 0] // 6
    assert starts[0] == 0 and starts[-1] + counts[-1] == n_alive
    assert np.all(starts[1:] == starts[:-1] + counts[:-1])  # contiguous, nothing dropped
