"""Nothing grows per frame or per step: what a frame or a step makes is released, so a window
runs for hours and a render for thousands of frames in the same memory.

The process's resident set is read after a warm-up (pipelines, caches and the allocators' pools
settle in the first frames) and again at the end; a leak of one bind group or staging buffer
a frame, or of a shader compiled again for each pass, shows as many MB. The default scene with
its pool capped, early in its run and on tiny frames, keeps each test to seconds on a CPU
adapter: a leak scales with frames and passes, not with particles or pixels.
"""

import numpy as np
import psutil
import pytest
import wgpu

from pywgsmoke import gpu, scenefile
from pywgsmoke.render import Renderer
from pywgsmoke.render.readback import read_texture
from pywgsmoke.sim import Simulation

#: Allowed growth of the resident set after the warm-up, MB (10^6 bytes).
GROWTH_MB = 30
WARM_UP = 20
FRAMES = 60
SIZE = (64, 36)


def rss_mb() -> float:
    return psutil.Process().memory_info().rss / 1e6


def small_default():
    return scenefile.replace_sim(scenefile.default(), max_particles=600)


def growth_over(count: int, warm_up: int, work, device) -> float:
    """MB the process grew from after ``warm_up`` calls of ``work(i)`` to after ``count``."""
    before = None
    for i in range(count):
        work(i)
        if i == warm_up - 1:
            gpu.sync(device)
            before = rss_mb()
    gpu.sync(device)
    return rss_mb() - before


def test_a_short_run_of_frames_does_not_grow_the_process(device):
    # The fast lane's check: 8 slices, frames of a still scene. A shader compiled again for
    # each pass (0.35 MB an eye slice on lavapipe once) would grow it by 56 MB here.
    config = small_default()
    sim = Simulation(config.sim, device=device)
    sim.advance(0.2)
    renderer = Renderer(device, SIZE, config.scene, config.render.replace(slices=8))
    images = []
    grown = growth_over(30, 10, lambda _i: images.append(renderer.render(sim, config.camera)),
                        device)
    assert grown <= GROWTH_MB, f"{grown:.1f} MB over 20 frames"
    assert images[-1][..., :3].std() > 2  # frames of the scene, not blank


@pytest.mark.parametrize("fast_encode, to_texture", [(True, False), (False, True)],
                         ids=["fast-array", "public-texture"])
@pytest.mark.slow
def test_frames_do_not_grow_the_process(device, fast_encode, to_texture):
    config = small_default()
    sim = Simulation(config.sim, device=device)
    renderer = Renderer(device, SIZE, config.scene, config.render, fast_encode=fast_encode)
    target = None
    if to_texture:
        target = device.create_texture(
            size=(*SIZE, 1), format="rgba8unorm-srgb",
            usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC)
    sim.advance(0.2)
    images = []

    def frame(_i):
        sim.step()
        images[:] = [renderer.render(sim, config.camera, target=target)]

    grown = growth_over(FRAMES, WARM_UP, frame, device)
    assert grown <= GROWTH_MB, f"{grown:.1f} MB over {FRAMES - WARM_UP} frames"
    assert sim.alive_count > 0
    last = images[0] if target is None else read_texture(device, target)
    assert last[..., :3].std() > 2  # frames of the scene, not blank


@pytest.mark.slow
def test_window_frames_do_not_grow_the_process(device):
    from rendercanvas.offscreen import RenderCanvas

    from pywgsmoke.app import SmokeApp

    clock = [100.0]
    canvas = RenderCanvas(size=SIZE)
    app = SmokeApp(canvas, small_default(), device=device, clock=lambda: clock[0], gui=False)

    images = []

    def frame(_i):
        clock[0] += 1 / 30
        images[:] = [canvas.draw()]
        assert images[0] is not None, "the draw function raised"

    try:
        grown = growth_over(FRAMES, WARM_UP, frame, device)
    finally:
        canvas.close()
    assert grown <= GROWTH_MB, f"{grown:.1f} MB over {FRAMES - WARM_UP} window frames"
    assert app.frames == FRAMES
    assert np.asarray(images[0])[..., :3].std() > 2  # frames of the scene, not blank


@pytest.mark.slow
def test_steps_do_not_grow_the_process(device):
    sim = Simulation(small_default().sim, device=device)
    grown = growth_over(2000, 200, lambda _i: sim.step(), device)
    assert grown <= GROWTH_MB, f"{grown:.1f} MB over 1800 steps"
    assert sim.alive_count > 0
