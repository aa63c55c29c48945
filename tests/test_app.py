"""The window's logic on rendercanvas's offscreen canvas, with injected pointer and key events
and a fake clock."""

import numpy as np
import pytest

from pywgsmoke import scenefile
from pywgsmoke.app import MAX_SIM_PER_FRAME, VIEWS, SmokeApp


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


@pytest.fixture
def app(device):
    from rendercanvas.offscreen import RenderCanvas

    config = scenefile.replace_sim(scenefile.default(), max_particles=3000)
    canvas = RenderCanvas(size=(160, 96))
    clock = FakeClock()
    viewer = SmokeApp(canvas, config, device=device, clock=clock, gui=False)
    viewer.test_clock = clock
    yield viewer
    canvas.close()


def frame(app, seconds=1 / 30):
    app.test_clock.t += seconds
    # A window's scheduler dispatches the queued events before each draw; the offscreen
    # canvas has no scheduler, so do what it would.
    app.canvas._process_events()
    image = app.canvas.draw()
    assert image is not None, "the draw function raised"
    return np.asarray(image)


def test_draws_the_scene_and_advances_with_wall_time(app):
    first = frame(app)
    assert first.shape == (96, 160, 4)
    assert first[..., :3].std() > 5  # not a flat colour
    for _ in range(20):
        frame(app, 1 / 30)
    # Real time: 20 frames of 1/30 s of wall time advance 2/3 s of simulation (+- a substep).
    assert abs(app.sim.time - 20 / 30) < 0.006
    assert app.sim.alive_count > 0


def test_slow_frames_slow_the_simulation_down(app):
    frame(app)
    frame(app, 1.0)  # a frame that took a second of wall time
    assert app.sim.time <= MAX_SIM_PER_FRAME + 1e-9
    assert app.speed < 0.1


def submit(app, **event):
    event.setdefault("modifiers", ())
    app.canvas.submit_event(event)


def drag(app, button, dx, dy, modifiers=()):
    submit(app, event_type="pointer_down", x=50, y=50, button=button, buttons=(button,),
           modifiers=modifiers)
    submit(app, event_type="pointer_move", x=50 + dx, y=50 + dy, button=0, buttons=(button,),
           modifiers=modifiers)
    submit(app, event_type="pointer_up", x=50 + dx, y=50 + dy, button=button, buttons=(),
           modifiers=modifiers)


def test_drag_orbits_the_camera(app):
    frame(app)
    yaw, pitch = app.camera.yaw, app.camera.pitch
    before = frame(app)
    drag(app, 1, 40, 10)
    after = frame(app)
    assert app.camera.yaw != yaw and app.camera.pitch != pitch
    assert np.abs(after.astype(int) - before.astype(int)).mean() > 1  # the picture moved


@pytest.mark.parametrize("button,modifiers", [(2, ()), (1, ("Shift",))],
                         ids=["right-drag", "shift-drag"])
def test_right_or_shift_drag_pans(app, button, modifiers):
    frame(app)
    target, yaw = app.camera.target, app.camera.yaw
    drag(app, button, 30, -20, modifiers)
    frame(app)
    assert app.camera.target != target
    assert app.camera.yaw == yaw


def test_wheel_zooms(app):
    distance = app.camera.distance
    submit(app, event_type="wheel", dx=0.0, dy=240.0, x=10, y=10, buttons=())
    frame(app)
    assert app.camera.distance > distance


def test_keys(app):
    frame(app)
    submit(app, event_type="key_down", key=" ")
    frame(app)
    assert app.paused
    t = app.sim.time
    frame(app, 0.5)
    assert app.sim.time == t  # paused: time stands still
    submit(app, event_type="key_down", key="s")
    frame(app)
    assert app.sim.time == pytest.approx(t + app.sim.params.dt)  # one step
    light = app.scene.light_direction
    submit(app, event_type="key_down", key="ArrowLeft")
    frame(app)
    assert app.scene.light_direction != light
    slices = app.render_params.slices
    submit(app, event_type="key_down", key="]")
    frame(app)
    assert app.render_params.slices == 2 * slices
    submit(app, event_type="key_down", key="r")
    frame(app)
    assert app.sim.alive_count == 0


def test_view_key_switches_the_pass_shown(app):
    images = {}
    for i, view in enumerate(VIEWS):
        submit(app, event_type="key_down", key=str(i + 1))
        images[view] = frame(app, 0.0)
        assert app.view == view
    submit(app, event_type="key_down", key="v")
    frame(app, 0.0)
    assert app.view == VIEWS[0]
    for view in VIEWS[1:]:
        diff = np.abs(images[view].astype(int) - images["final"].astype(int)).mean()
        assert diff > 2, f"view {view} shows the same picture as the final image"


def test_panel_with_imgui(device):
    pytest.importorskip("imgui_bundle")
    from rendercanvas.offscreen import RenderCanvas

    config = scenefile.replace_sim(scenefile.default(), max_particles=2000)
    canvas = RenderCanvas(size=(320, 240))
    viewer = SmokeApp(canvas, config, device=device, clock=FakeClock(), gui=True)
    assert viewer.gui is not None
    image = canvas.draw()
    assert image is not None
    viewer.set_sim_params(viscosity=0.05, wind=(0.5, 0.0, 0.0))
    assert viewer.sim.params.viscosity == 0.05
    assert canvas.draw() is not None
    canvas.close()
