"""The window's logic on rendercanvas's offscreen canvas, with injected pointer and key events
and a fake clock."""

import numpy as np
import pytest

from pywgsmoke import scenefile
from pywgsmoke.app import HELP_ROWS, HELP_TITLE, MAX_SIM_PER_FRAME, VIEWS, SmokeApp
from pywgsmoke.app.interaction import MAX_SPHERE_SPEED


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


@pytest.mark.slow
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


@pytest.mark.slow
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
    for start, key in ((512, "]"), (1, "[")):  # held at RenderParams.slices' declared bounds
        app.set_render_params(slices=start)
        app.handle_key(key)
        assert app.render_params.slices == start, key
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


@pytest.mark.slow
def test_panel_with_imgui(device):
    pytest.importorskip("imgui_bundle")
    from rendercanvas.offscreen import RenderCanvas

    from pywgsmoke.app.panel import widgets
    from pywgsmoke.render.params import RenderParams
    from pywgsmoke.sim.params import SimParams

    config = scenefile.replace_sim(scenefile.default(), max_particles=2000)
    canvas = RenderCanvas(size=(320, 240))
    viewer = SmokeApp(canvas, config, device=device, clock=FakeClock(), gui=True)
    assert viewer.gui is not None
    # The sliders are the declared ones (tests/test_app_panel.py checks them against the specs).
    assert viewer.panel.physics == widgets(SimParams)
    assert viewer.panel.rendering == widgets(RenderParams)
    image = canvas.draw()
    assert image is not None
    viewer.set_sim_params(viscosity=0.05, wind=(0.5, 0.0, 0.0))
    assert viewer.sim.params.viscosity == 0.05
    assert canvas.draw() is not None
    # A drag that starts on the panel (its slider) leaves the camera where it is; one beside
    # it orbits.
    x0, y0, x1, y1 = viewer.panel.rects[0]
    assert x1 - x0 > 100 and y1 - y0 > 50
    yaw = viewer.camera.yaw
    for x in (x0 + 40, x1 + 20):
        viewer.handle_event({"event_type": "pointer_down", "x": x, "y": y0 + 40, "button": 1,
                             "modifiers": ()})
        viewer.handle_event({"event_type": "pointer_move", "x": x + 30, "y": y0 + 40,
                             "modifiers": ()})
        viewer.handle_event({"event_type": "pointer_up", "x": x + 30, "y": y0 + 40,
                             "button": 1, "modifiers": ()})
        assert (viewer.camera.yaw == yaw) == (x < x1), x
    canvas.close()


def test_the_panels_physics_are_the_scenes_at_any_resolution(device):
    # The panel shows and changes the scene's parameters; the simulation runs them resolved.
    from rendercanvas.offscreen import RenderCanvas

    config = scenefile.replace_sim(scenefile.default(), max_particles=500, resolution=1.5)
    canvas = RenderCanvas(size=(64, 48))
    viewer = SmokeApp(canvas, config, device=device, clock=FakeClock(), gui=False)
    assert viewer.sim_params == config.sim and viewer.sim.capacity == 1688
    viewer.set_sim_params(emit_rate=100.0)
    assert viewer.sim_params.emit_rate == 100.0 and viewer.sim.params.emit_rate == 337.5
    assert viewer.sim.params.smoothing_radius == 0.06 / 1.5
    canvas.close()


def test_camera_key_resets_the_view(app):
    submit(app, event_type="key_down", key=" ")  # paused: only the camera changes the picture
    start = frame(app)
    drag(app, 1, 60, 25)
    drag(app, 2, 40, -30)
    submit(app, event_type="wheel", dx=0.0, dy=600.0, x=10, y=10, buttons=())
    moved = frame(app)
    assert app.camera != app.config.camera
    assert np.abs(moved.astype(int) - start.astype(int)).mean() > 1
    submit(app, event_type="key_down", key="c")
    back = frame(app)
    assert app.camera == app.config.camera
    assert app.camera is not app.config.camera  # later drags must not move the scene's camera
    assert np.array_equal(back, start)


def test_help_key_without_panel_prints_and_titles(app):
    import io

    titles = []
    app.canvas.set_title = titles.append
    app.help_stream = io.StringIO()
    frame(app)
    submit(app, event_type="key_down", key="h")
    frame(app)
    printed = app.help_stream.getvalue()
    for key, action in HELP_ROWS:
        assert key in printed and action in printed
    assert titles[-1] == HELP_TITLE
    assert "c camera" in HELP_TITLE and "h help" in HELP_TITLE
    submit(app, event_type="key_down", key="h")
    frame(app, 1.5)
    assert "particles" in titles[-1] and titles[-1] != HELP_TITLE
    assert app.help_stream.getvalue() == printed  # printed once, when it was switched on


@pytest.mark.slow
def test_title_figures_refresh_by_time_at_low_fps(app):
    titles = []
    app.canvas.set_title = titles.append
    for _ in range(7):  # 3 FPS: two seconds of frames
        frame(app, 1 / 3)
    assert len(titles) >= 2  # once a second, not every 30th frame
    assert app.alive > 0 and f"{app.alive} particles" in titles[-1]
    assert app.fps == pytest.approx(3.0, rel=0.01)
    assert "3.0 FPS" in titles[-1]


def test_backend_names_pick_their_module(monkeypatch):
    import sys
    import types

    from pywgsmoke.app import backends as app_module

    fake = types.ModuleType("rendercanvas.pyqt6")
    monkeypatch.setitem(sys.modules, "PyQt6", types.ModuleType("PyQt6"))
    monkeypatch.setitem(sys.modules, "PyQt6.QtWidgets", types.ModuleType("PyQt6.QtWidgets"))
    monkeypatch.setitem(sys.modules, "rendercanvas.pyqt6", fake)
    # Only PyQt6 installed: "qt" goes past PySide6 to it, and its own name gives it too.
    monkeypatch.setattr(app_module, "_installed", lambda name: name == "PyQt6")
    assert app_module.backend_module("qt") is fake
    assert app_module.backend_module("pyqt6") is fake
    assert app_module.backend_module("PyQt6") is fake
    monkeypatch.setenv("RENDERCANVAS_BACKEND", "qt")
    assert app_module.backend_module("auto") is fake
    with pytest.raises(app_module.BackendError, match="PySide6 is not installed"):
        app_module.backend_module("pyside6")
    monkeypatch.setattr(app_module, "_installed", lambda name: False)
    with pytest.raises(app_module.BackendError, match=r"no Qt binding installed.*pywgsmoke\[qt\]"):
        app_module.backend_module("qt")
    with pytest.raises(ValueError, match="backend='tk'"):
        app_module.backend_module("tk")
    monkeypatch.delenv("RENDERCANVAS_BACKEND")
    import rendercanvas.glfw

    assert app_module.backend_module("glfw") is rendercanvas.glfw


@pytest.mark.slow
def test_compact_panel_on_a_notebook_sized_canvas(device):
    pytest.importorskip("imgui_bundle")
    from imgui_bundle import imgui
    from rendercanvas.offscreen import RenderCanvas

    config = scenefile.replace_sim(scenefile.default(), max_particles=2000)
    panels = {}
    for width in (640, 1280):
        canvas = RenderCanvas(size=(width, 360))
        viewer = SmokeApp(canvas, config, device=device, clock=FakeClock(), gui=True)
        for _ in range(3):  # an auto-resized window takes its size from the frames before
            assert canvas.draw() is not None
        imgui.set_current_context(viewer.gui.imgui_context)
        window = imgui.internal.find_window_by_name("pywgsmoke")
        panels[width] = (window.size.x, window.size.y)
        canvas.close()
    # On a notebook-sized view the panel is narrow and its sections start closed: it covers
    # a fifth of the view (the full panel would cover half). The full-size one opens them.
    assert panels[640][0] * panels[640][1] < 0.2 * 640 * 360
    assert panels[1280][0] > panels[640][0] and panels[1280][1] > 300


@pytest.mark.parametrize("width,height", [(960, 540), (640, 360)])
@pytest.mark.slow
def test_help_key_with_panel_opens_the_keys_beside_it(device, width, height):
    pytest.importorskip("imgui_bundle")
    from imgui_bundle import imgui
    from rendercanvas.offscreen import RenderCanvas

    config = scenefile.replace_sim(scenefile.default(), max_particles=2000)
    canvas = RenderCanvas(size=(width, height))
    viewer = SmokeApp(canvas, config, device=device, clock=FakeClock(), gui=True)

    def keys_window():
        for _ in range(3):  # auto-resized windows settle over a frame or two
            canvas._process_events()
            assert canvas.draw() is not None
        imgui.set_current_context(viewer.gui.imgui_context)
        return imgui.internal.find_window_by_name("Keys")

    assert keys_window() is None  # closed at first
    canvas.submit_event({"event_type": "key_down", "key": "h", "modifiers": ()})
    window = keys_window()
    assert viewer.show_help and window is not None and window.active
    panel = imgui.internal.find_window_by_name("pywgsmoke")
    assert window.pos.x >= panel.pos.x + panel.size.x  # beside the panel, not over it
    # The whole table shows: the window fits the canvas and does not scroll.
    assert window.pos.x + window.size.x <= width and window.pos.y + window.size.y <= height
    assert not window.scrollbar_y
    assert window.size.y > len(HELP_ROWS) * imgui.get_text_line_height()
    canvas.submit_event({"event_type": "key_down", "key": "h", "modifiers": ()})
    assert not keys_window().active and not viewer.show_help
    canvas.close()


def pixel_of(app, point):
    """Logical pixel (x, y) of a world point in the app's view."""
    from pywgsmoke.render.frame import world_to_pixel

    u, v, _ = world_to_pixel(app.camera, app.canvas.get_logical_size(), tuple(point))
    return u, v


@pytest.mark.slow
def test_ctrl_drag_moves_a_sphere_through_the_smoke(app):
    frame(app)
    center, radius = app.sim.spheres[0]
    x, y = pixel_of(app, center)
    submit(app, event_type="pointer_down", x=x, y=y, button=1, modifiers=("Control",))
    yaw = app.camera.yaw
    submit(app, event_type="pointer_move", x=x + 12, y=y, button=1, modifiers=("Control",))
    frame(app, 1 / 30)
    moved, _ = app.sim.spheres[0]
    assert app.camera.yaw == yaw  # a sphere was dragged, the camera did not orbit
    assert moved[0] - center[0] > 0.02  # to the right of the view, toward +x here
    # It moves at the speed that got it there within the frame, and is drawn there (the
    # renderer draws the simulation's world).
    velocity = app.sim._spheres[0]["velocity"]
    # At most the drag's speed limit (float32's rounding of it).
    assert 0 < np.linalg.norm(velocity) <= MAX_SPHERE_SPEED * (1 + 1e-6)
    assert app.renderer.world.spheres[0][0] == moved
    submit(app, event_type="pointer_up", x=x + 12, y=y, button=1)
    frame(app)
    assert not app.sim._spheres[0]["velocity"].any()  # put down at rest
    # A ctrl-click off every sphere orbits nothing and moves nothing.
    submit(app, event_type="pointer_down", x=2, y=2, button=1, modifiers=("Control",))
    assert app._drag is None


def test_middle_button_blows_a_fan_while_held(app):
    frame(app)
    w, h = app.canvas.get_logical_size()
    submit(app, event_type="pointer_down", x=w / 2, y=h / 2, button=3)
    frame(app)
    position, velocity, radius, length = app.sim._fan
    np.testing.assert_allclose(np.linalg.norm(velocity), 3.0, rtol=1e-5)
    np.testing.assert_allclose(velocity / 3.0, np.asarray(app.camera.forward), atol=1e-3)
    submit(app, event_type="pointer_up", x=w / 2, y=h / 2, button=3)
    frame(app)
    assert app.sim._fan is None
