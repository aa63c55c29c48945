"""The desktop window: the simulation live, an orbit camera, keys, the title and a panel.

:class:`SmokeApp` holds the viewer's state and logic and works on any rendercanvas canvas
(a glfw or Qt window, a Jupyter widget from :func:`notebook`, or the offscreen canvas the
tests drive with injected events).

Controls: drag to orbit; right-drag or shift-drag to pan; wheel to zoom; ctrl-drag a sphere to
move it through the smoke (it pushes the smoke); hold the middle button (or alt-drag) for a fan
blowing air where the cursor points. Keys: space pause,
s single step (while paused), r reset the simulation, c reset the camera, arrows move the
sun, [ and ] fewer / more slices, v (or 1-4) the view: final image, shadow map, light buffer,
occlusion image; h help (a window of the keys beside the panel with the gui extra, else
printed to the terminal and shown in the title); Escape closes the window.
"""

from __future__ import annotations

import dataclasses
import math
import time

VIEWS = ("final", "shadow_map", "light_buffer", "occlusion")

#: (input, what it does) for the help in the terminal and in the panel.
HELP_ROWS = (
    ("drag", "orbit"),
    ("right-drag", "pan (or shift-drag)"),
    ("wheel", "zoom"),
    ("ctrl-drag", "move a sphere: it pushes the smoke"),
    ("alt-drag", "a fan blowing where you point (or middle)"),
    ("space", "pause / resume"),
    ("s", "one step (pauses)"),
    ("r", "reset the simulation"),
    ("c", "reset the camera"),
    ("arrows", "move the sun"),
    ("[ ]", "halve / double the slices"),
    ("v, 1-4", "view: final, shadow map, light buffer, occlusion"),
    ("h", "help on / off"),
    ("Escape", "quit"),
)

HELP = "\n".join(f"{key:11s} {action}" for key, action in HELP_ROWS)

#: The keys in one line, for the title bar while help is on (a title has one line).
HELP_TITLE = ("pywgsmoke keys: drag orbit, right/shift-drag pan, wheel zoom, ctrl-drag a sphere, "
              "middle/alt-drag fan, space pause, s step, r reset, c camera, arrows sun, "
              "[ ] slices, v/1-4 view, h help, Esc quit")

#: The fan of the window (middle button or alt-drag): the air's speed on its axis (m/s), its
#: radius (m), and how far it blows beyond the point under the cursor (m).
FAN_SPEED = 3.0
FAN_RADIUS = 0.25
FAN_REACH = 1.5
#: Fastest a dragged sphere moves through the smoke, m/s (a fast flick would fling it).
MAX_SPHERE_SPEED = 6.0

#: Wall seconds between refreshes of the figures in the title and the panel (FPS, particle
#: count, GPU ms): each refresh waits for the GPU, so not every frame, but often enough to
#: follow a slow adapter (at 3 FPS a frame count would leave them stale for many seconds).
STATS_INTERVAL = 1.0

#: Below this canvas width (logical px) the panel is narrower and starts with its sections
#: closed, so it leaves most of a notebook-sized view free.
COMPACT_WIDTH = 900

#: Most simulated seconds one frame may advance: a slow machine runs slower than real time
#: instead of spiralling into ever longer frames.
MAX_SIM_PER_FRAME = 0.05


#: The Qt bindings in the order ``--backend qt`` tries them (rendercanvas's order).
QT_BINDINGS = ("PySide6", "PyQt6", "PySide2", "PyQt5")

#: The names ``open_window`` (and ``pywgsmoke run --backend``) accepts.
BACKENDS = ("auto", "glfw", "qt", *(b.lower() for b in QT_BINDINGS))

#: The window's size unless asked otherwise, logical px.
WINDOW_SIZE = (1280, 720)

#: A notebook widget's size until the browser reports the one it shows, logical px.
NOTEBOOK_SIZE = (640, 360)


class NoDisplayError(RuntimeError):
    """No window system is available."""


class BackendError(NoDisplayError):
    """The window toolkit asked for is not installed or does not load."""


def backend_module(backend: str = "auto"):
    """The rendercanvas backend module (with its ``RenderCanvas`` and ``loop``) for ``backend``.

    "glfw": glfw (a dependency of pywgsmoke). "qt": the first Qt binding of QT_BINDINGS that
    imports. "pyside6", "pyqt6", "pyside2", "pyqt5": that binding. "auto": rendercanvas's own
    choice, which is glfw unless RENDERCANVAS_BACKEND names another (a Qt name there is
    treated as above). BackendError names what is missing.
    """
    import importlib
    import os

    name = backend.strip().lower()
    if name not in BACKENDS:
        raise ValueError(f"backend={backend!r}: one of {', '.join(BACKENDS)}")
    if name == "auto":
        chosen = os.environ.get("RENDERCANVAS_BACKEND", "").strip().lower()
        if chosen not in BACKENDS[1:]:
            return importlib.import_module("rendercanvas.auto")
        # rendercanvas.auto would import rendercanvas.qt before any binding, fail, and fall
        # back to glfw without a word; pick the binding here instead.
        name = chosen
    if name == "glfw":
        try:
            return importlib.import_module("rendercanvas.glfw")
        except ImportError as exc:
            raise BackendError(f"backend glfw does not load: {exc}") from None
    if name == "qt":
        broken = []
        for binding in QT_BINDINGS:
            try:
                return _qt_backend(binding)
            except BackendError as exc:
                if _installed(binding):
                    broken.append(str(exc))
        if broken:
            raise BackendError("; ".join(broken))
        raise BackendError(
            f"backend qt: no Qt binding installed (tried {', '.join(QT_BINDINGS)}); "
            'pip install "pywgsmoke[qt]" installs PySide6')
    binding = {b.lower(): b for b in QT_BINDINGS}[name]
    return _qt_backend(binding)


def _installed(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def _qt_backend(binding: str):
    import importlib

    if not _installed(binding):
        raise BackendError(f"backend {binding.lower()}: {binding} is not installed "
                           f"(pip install {binding})")
    try:
        importlib.import_module(f"{binding}.QtWidgets")
    except ImportError as exc:
        # Installed but missing a system library: the loader's message names it.
        raise BackendError(f"backend {binding.lower()}: {binding} does not import ({exc})") \
            from None
    return importlib.import_module(f"rendercanvas.{binding.lower()}")


class SmokeApp:
    """The interactive viewer on ``canvas``.

    ``config``: a :class:`pywgsmoke.scenefile.SceneConfig`. ``clock``: seconds (monotonic); the
    tests pass a fake one so time is deterministic. ``gui``: use the imgui panel when
    imgui-bundle is installed (None: when available; False: never, True: required).
    ``help_stream``: where ``h`` prints the keys without the panel (None: stdout).
    ``size``: (width, height) px of the renderer while the canvas has no size of its own yet (a
    notebook widget no browser has shown: 1 x 1); None: the canvas's size.
    """

    def __init__(self, canvas, config, device=None, clock=time.perf_counter, gui=None,
                 help_stream=None, size=None):
        from . import gpu
        from .gpu import FrameTimer
        from .render.renderer import Renderer
        from .sim import Simulation

        self.canvas = canvas
        self.config = config
        self.device = device or gpu.get_device()
        self.clock = clock
        self.camera = dataclasses.replace(config.camera)
        self.scene = config.scene
        self.render_params = config.render
        self.sim = Simulation(config.sim, device=self.device)
        self.context = canvas.get_wgpu_context()
        self.format = self.context.get_preferred_format(self.device.adapter)
        self.context.configure(device=self.device, format=self.format)
        width, height = canvas.get_physical_size()
        if size is not None and width <= 1 and height <= 1:
            width, height = size
        self.renderer = Renderer(self.device, (max(width, 1), max(height, 1)), self.scene,
                                 self.render_params)
        self.timer = FrameTimer(self.device)
        self.paused = False
        self.step_once = False
        self.view = "final"
        self.show_help = False
        self.help_stream = help_stream
        self.fps = 0.0
        self.speed = 1.0  # simulated seconds per wall second, last frame
        self.pass_ms: dict[str, float] = {}
        self.alive = 0  # living particles, as of the last refresh
        self.frames = 0
        self._stats_time = None  # clock() of the last refresh of the figures
        self._last_time = None
        self._drag = None  # (mode, x, y) while a button is held
        self._grab = None  # (sphere index, its depth along the view axis) while dragged
        self._sphere_target = None  # where the cursor has the dragged sphere, world m
        self._fps_frames = 0  # frames drawn since the last refresh
        self.gui = None
        if gui is not False:
            self.gui = self._make_gui(required=gui is True)
        canvas.add_event_handler(self.handle_event, "pointer_down", "pointer_move",
                                 "pointer_up", "wheel", "key_down")
        canvas.request_draw(self.draw)

    # ----------------------------------------------------------------------------------------
    # Input

    def handle_event(self, event: dict) -> None:
        kind = event["event_type"]
        if kind == "pointer_down":
            modifiers = event.get("modifiers", ())
            button = event.get("button")
            if button == 3 or (button == 1 and "Alt" in modifiers):
                self._drag = ("fan", event["x"], event["y"])
                self.aim_fan(event["x"], event["y"])
            elif button == 1 and "Control" in modifiers:
                picked = self.pick_sphere(event["x"], event["y"])
                if picked is not None:
                    self._drag = ("sphere", event["x"], event["y"])
                    self._grab = picked
            elif button in (1, 2):
                mode = "pan" if button == 2 or "Shift" in modifiers else "orbit"
                self._drag = (mode, event["x"], event["y"])
        elif kind == "pointer_up":
            if self._drag is not None and self._drag[0] == "fan":
                self.sim.set_fan()
            if self._drag is not None and self._drag[0] == "sphere":
                self.release_sphere()
            self._drag = None
        elif kind == "pointer_move" and self._drag is not None:
            mode, x0, y0 = self._drag
            dx, dy = event["x"] - x0, event["y"] - y0
            self._drag = (mode, event["x"], event["y"])
            if mode == "fan":
                self.aim_fan(event["x"], event["y"])
            elif mode == "sphere":
                self.drag_sphere(event["x"], event["y"])
            elif mode == "orbit":
                self.camera.orbit(-0.3 * dx, 0.3 * dy)
            else:
                height = max(self.canvas.get_logical_size()[1], 1.0)
                self.camera.pan(-dx / height, dy / height)
        elif kind == "wheel":
            self.camera.zoom(math.exp(0.002 * event.get("dy", 0.0)))
        elif kind == "key_down":
            self.handle_key(event["key"])

    def handle_key(self, key: str) -> None:
        if key == " ":
            self.paused = not self.paused
        elif key == "s":
            self.paused = True
            self.step_once = True
        elif key == "r":
            self.reset()
        elif key == "c":
            self.reset_camera()
        elif key in ("ArrowLeft", "ArrowRight", "ArrowUp", "ArrowDown"):
            turn = {"ArrowLeft": (-10, 0), "ArrowRight": (10, 0), "ArrowUp": (0, 5),
                    "ArrowDown": (0, -5)}[key]
            self.move_light(*turn)
        elif key == "[":
            self.set_render_params(slices=max(1, self.render_params.slices // 2))
        elif key == "]":
            self.set_render_params(slices=min(512, self.render_params.slices * 2))
        elif key == "v":
            self.view = VIEWS[(VIEWS.index(self.view) + 1) % len(VIEWS)]
        elif key in ("1", "2", "3", "4"):
            self.view = VIEWS[int(key) - 1]
        elif key == "h":
            self.toggle_help()
        elif key == "Escape":
            self.canvas.close()

    # ----------------------------------------------------------------------------------------
    # Pushing the smoke around

    def _ray(self, x: float, y: float):
        """(camera position, unit direction) through logical pixel (x, y), world."""
        width, height = self.canvas.get_logical_size()
        return self.camera.position, self.camera.ray(x, y, max(width, 1.0), max(height, 1.0))

    def pick_sphere(self, x: float, y: float):
        """(index, distance along the view axis) of the nearest sphere under (x, y), or None."""
        origin, ray = self._ray(x, y)
        best = None
        for i, (center, radius) in enumerate(self.sim.spheres):
            to_center = [c - o for c, o in zip(center, origin)]
            along = sum(a * b for a, b in zip(to_center, ray))
            miss2 = sum(a * a for a in to_center) - along * along
            if along > 0 and miss2 <= radius * radius and (best is None or along < best[1]):
                best = (i, along)
        if best is None:
            return None
        i, _ = best
        depth = sum(a * b for a, b in zip([c - o for c, o in zip(self.sim.spheres[i][0],
                                                                 origin)], self.camera.forward))
        return i, depth

    def drag_sphere(self, x: float, y: float) -> None:
        """The grabbed sphere to the point under (x, y), at its depth from the camera; it
        moves there over the next frame (advance)."""
        i, depth = self._grab
        origin, ray = self._ray(x, y)
        along = depth / max(sum(a * b for a, b in zip(ray, self.camera.forward)), 1e-6)
        p = self.sim.params
        radius = p.spheres[i][1]
        target = [o + r * along for o, r in zip(origin, ray)]
        # Kept inside the box (the floor included), where the smoke is.
        self._sphere_target = tuple(min(max(t, lo + radius), hi - radius)
                                    for t, lo, hi in zip(target, p.domain_min, p.domain_max))

    def release_sphere(self) -> None:
        """The dragged sphere stays where it is, at rest."""
        i, _ = self._grab
        self.sim.move_sphere(i, self.sim.spheres[i][0], (0.0, 0.0, 0.0))
        self._grab = self._sphere_target = None

    def aim_fan(self, x: float, y: float) -> None:
        """A fan at the camera blowing along the ray through (x, y), as far as the target's
        distance and FAN_REACH beyond."""
        origin, ray = self._ray(x, y)
        velocity = [FAN_SPEED * r for r in ray]
        self.sim.set_fan(tuple(origin), tuple(velocity), radius=FAN_RADIUS,
                         length=self.camera.distance + FAN_REACH)

    def _move_grabbed_sphere(self, seconds: float) -> None:
        """Move the dragged sphere to where the cursor has it, at the speed that takes it
        there in this frame's simulated ``seconds`` (at most MAX_SPHERE_SPEED)."""
        if self._grab is None or self._sphere_target is None:
            return
        i, _ = self._grab
        here = self.sim.spheres[i][0]
        step = [t - h for t, h in zip(self._sphere_target, here)]
        distance = math.sqrt(sum(s * s for s in step))
        if distance == 0 or seconds <= 0:
            return
        reach = min(distance, MAX_SPHERE_SPEED * seconds)
        center = tuple(h + s * reach / distance for h, s in zip(here, step))
        velocity = tuple(s * reach / distance / seconds for s in step)
        self.sim.move_sphere(i, center, velocity)
        self.set_scene(spheres=self.sim.spheres)

    # ----------------------------------------------------------------------------------------
    # Changes

    def reset(self) -> None:
        self.sim.reset()

    def reset_camera(self) -> None:
        """Back to the scene's camera (after orbits, pans and zooms lost the box)."""
        self.camera = dataclasses.replace(self.config.camera)

    def toggle_help(self) -> None:
        """Show or hide the keys: a window beside the panel, or without the panel the title
        bar (until h again) and the terminal, where a window's title may be cut short."""
        import sys

        self.show_help = not self.show_help
        if self.gui is None:
            if self.show_help:
                stream = self.help_stream or sys.stdout
                print("pywgsmoke keys:\n  " + HELP.replace("\n", "\n  "), file=stream,
                      flush=True)
            self.canvas.set_title(self.title())

    def move_light(self, d_azimuth: float, d_elevation: float) -> None:
        """Turn the sun by degrees around the vertical and up/down (kept 2..88 degrees high)."""
        x, y, z = self.scene.light_direction
        azimuth = math.degrees(math.atan2(z, x)) + d_azimuth
        elevation = math.degrees(math.asin(max(-1.0, min(1.0, y))))
        elevation = max(2.0, min(88.0, elevation + d_elevation))
        a, e = math.radians(azimuth), math.radians(elevation)
        direction = (math.cos(e) * math.cos(a), math.sin(e), math.cos(e) * math.sin(a))
        self.set_scene(light_direction=direction)

    def set_scene(self, **changes) -> None:
        self.scene = self.scene.replace(**changes).validated()
        self.renderer.set_scene(self.scene)

    def set_render_params(self, **changes) -> None:
        """New render parameters (validated). The renderer takes them in place; one that sizes
        a texture (Renderer.SIZED) makes a new renderer."""
        from .render.renderer import Renderer

        params = self.render_params.replace(**changes)
        if params == self.render_params:
            return
        self.render_params = params
        if not self.renderer.set_params(params):
            self.renderer = Renderer(self.device, self.renderer.size, self.scene, params)

    def set_sim_params(self, **changes) -> None:
        """Physics changes take effect at the next step (the particles stay)."""
        self.sim.set_params(self.sim.params.replace(**changes))

    # ----------------------------------------------------------------------------------------
    # The frame

    def advance(self) -> None:
        """Advance simulated time with wall time (substeps <= dt), unless paused."""
        now = self.clock()
        elapsed = 0.0 if self._last_time is None else now - self._last_time
        self._last_time = now
        if self.paused:
            if self.step_once:
                self.sim.step()
                self.step_once = False
            self.speed = 0.0
            return
        seconds = min(elapsed, MAX_SIM_PER_FRAME)
        self._move_grabbed_sphere(seconds)
        if seconds > 0:
            self.sim.advance(seconds)
        if self.sim.params.sphere_paths and self.sim.spheres != self.scene.spheres:
            self.set_scene(spheres=self.sim.spheres)
        self.speed = seconds / elapsed if elapsed > 0 else 1.0

    def draw(self) -> None:
        self.advance()
        texture = self.context.get_current_texture()
        start = self.clock()
        timed = self._stats_time is None or start - self._stats_time >= STATS_INTERVAL
        if timed:
            self.timer.begin()
        self.renderer.view = self.view
        self.renderer.render(self.sim, self.camera, target=texture,
                             timer=self.timer if timed else None)
        if timed:
            # Readbacks wait for the GPU: the figures refresh every STATS_INTERVAL only.
            self.pass_ms = self.timer.read()
            self.alive = self.sim.alive_count
            if self._stats_time is not None and start > self._stats_time:
                self.fps = self._fps_frames / (start - self._stats_time)
            self._fps_frames, self._stats_time = 0, start
        if self.gui is not None:
            self.gui.render()
        self.frames += 1
        self._fps_frames += 1
        if timed:
            self.canvas.set_title(self.title())

    def snapshot(self) -> None:
        """Draw a frame now and put it into the notebook cell's output as an image, kept in a
        saved notebook. For a notebook widget's canvas (:func:`notebook`): the image is in the
        output when the cell ends, in a browser as in a notebook run headless
        (``jupyter execute``), since the frame is drawn and read back within the cell."""
        if not hasattr(self.canvas, "snapshot"):
            raise TypeError(f"snapshot() needs a notebook widget's canvas (pywgsmoke.app."
                            f"notebook()); this one is a {type(self.canvas).__name__}")
        # The widget's snapshot() shows a placeholder, replaced by the next frame it presents;
        # force_draw() presents one at once, while the cell's output is still open.
        self.canvas.snapshot()
        self.canvas.force_draw()

    def title(self) -> str:
        if self.show_help and self.gui is None:
            return HELP_TITLE
        state = "paused" if self.paused else f"x{self.speed:.2f} real time"
        gpu_ms = sum(self.pass_ms.values())
        return (f"pywgsmoke - {self.fps:.1f} FPS - {self.alive} particles - "
                f"GPU {gpu_ms:.1f} ms - {state} - view {self.view} (h: help)")

    # ----------------------------------------------------------------------------------------
    # The imgui panel

    def _make_gui(self, required: bool):
        try:
            from imgui_bundle import imgui
            from wgpu.utils.imgui import ImguiRenderer
        except ImportError:
            if required:
                raise
            return None
        renderer = ImguiRenderer(self.device, self.canvas, render_target_format=self.format)
        self._imgui = imgui
        renderer.set_gui(self._panel)
        return renderer

    def panel_width(self) -> float:
        """The panel's width, logical px: narrower on a small canvas (a notebook's)."""
        return 230.0 if self.compact else 330.0

    @property
    def compact(self) -> bool:
        return self.canvas.get_logical_size()[0] < COMPACT_WIDTH

    def _panel(self) -> None:
        imgui = self._imgui
        width = self.panel_width()
        height = max(self.canvas.get_logical_size()[1] - 20.0, 50.0)
        imgui.set_next_window_pos((10, 10), imgui.Cond_.once)
        # A fixed width and a height that follows the open sections, up to the canvas.
        imgui.set_next_window_size_constraints((width, 0.0), (width, height))
        section = 0 if self.compact else imgui.TreeNodeFlags_.default_open
        imgui.begin("pywgsmoke", None, imgui.WindowFlags_.always_auto_resize)
        # Sliders share the row with their label; keep the label readable on a narrow panel.
        imgui.push_item_width(width * (0.5 if self.compact else 0.55))
        imgui.text(f"{self.fps:.1f} FPS, {self.alive} particles")
        imgui.text(f"{'paused' if self.paused else f'x{self.speed:.2f} real time'}, "
                   f"t = {self.sim.time:.2f} s")
        if self.pass_ms and imgui.collapsing_header("GPU ms per pass"):
            for name, ms in self.pass_ms.items():
                imgui.text(f"{name:24s} {ms:7.3f}")
        if imgui.collapsing_header("Physics", section):
            p = self.sim.params
            changes = {}
            for name, low, high in (("stiffness", 0.1, 20.0), ("viscosity", 0.0, 0.2),
                                    ("buoyancy", 0.0, 20.0), ("air_drag", 0.0, 20.0),
                                    ("emit_rate", 0.0, 2000.0)):
                moved, value = imgui.slider_float(name, getattr(p, name), low, high)
                if moved:
                    changes[name] = max(value, 1e-6) if name == "stiffness" else value
            moved, wind = imgui.slider_float3("wind", list(p.wind), -2.0, 2.0)
            if moved:
                changes["wind"] = tuple(wind)
            if changes:
                self.set_sim_params(**changes)
        if imgui.collapsing_header("Rendering", section):
            r = self.render_params
            changes = {}
            moved, slices = imgui.slider_int("slices", r.slices, 1, 256)
            if moved:
                changes["slices"] = slices
            for name, low, high in (("sprite_size", 0.2, 5.0), ("sprite_alpha", 0.0, 1.0),
                                    ("shadow_alpha", 0.0, 0.5), ("exposure", 0.1, 5.0),
                                    ("shaft_exposure", 0.0, 1.0)):
                moved, value = imgui.slider_float(name, getattr(r, name), low, high)
                if moved:
                    changes[name] = value
            if changes:
                self.set_render_params(**changes)
            current = VIEWS.index(self.view)
            moved, current = imgui.combo("view", current, list(VIEWS))
            if moved:
                self.view = VIEWS[current]
        if imgui.button("pause" if not self.paused else "resume"):
            self.paused = not self.paused
        imgui.same_line()
        if imgui.button("step"):
            self.handle_key("s")
        imgui.same_line()
        if imgui.button("reset"):
            self.reset()
        imgui.same_line()
        if imgui.button("camera"):
            self.reset_camera()
        _, self.show_help = imgui.checkbox("keys (h)", self.show_help)
        imgui.pop_item_width()
        imgui.end()
        if self.show_help:
            self._keys_window(imgui, 10.0 + width + 10.0)

    def _keys_window(self, imgui, x: float) -> None:
        # Its own window beside the panel, sized to the table: never scrolled, whatever the
        # panel has open; its close button or h hides it.
        imgui.set_next_window_pos((x, 10), imgui.Cond_.appearing)
        expanded, keep = imgui.begin("Keys", True, imgui.WindowFlags_.always_auto_resize)
        if expanded and imgui.begin_table("keys", 2):
            # Wrap the longer actions so the window ends inside a narrow canvas; a fixed wrap
            # position, since an auto-resized window has no width of its own to wrap at.
            key_width = imgui.calc_text_size("right-drag").x
            room = self.canvas.get_logical_size()[0] - x - key_width - 50.0
            for key, action in HELP_ROWS:
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text(key)
                imgui.table_next_column()
                imgui.push_text_wrap_pos(imgui.get_cursor_pos_x() + max(room, 120.0))
                imgui.text(action)
                imgui.pop_text_wrap_pos()
            imgui.end_table()
        imgui.end()
        self.show_help = bool(keep)


def open_window(config, title: str = "pywgsmoke", backend: str = "auto",
                size: tuple[int, int] = WINDOW_SIZE):
    """Create the window canvas; NoDisplayError without a display, BackendError without the
    toolkit.

    ``backend``: one of BACKENDS (see :func:`backend_module`). ``size``: (width, height),
    logical px.
    """
    import os

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and \
            os.name == "posix" and not _is_macos():
        raise NoDisplayError(
            "no display: the window needs a desktop session; use `pywgsmoke render` for "
            "offscreen frames and videos")
    if os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and \
            os.name == "posix" and not _is_macos():
        check_x_display(os.environ["DISPLAY"])
    module = backend_module(backend)
    canvas = module.RenderCanvas(size=tuple(size), title=title, update_mode="continuous",
                                 max_fps=120)
    return canvas, module.loop


def check_x_display(display: str) -> None:
    """NoDisplayError unless an X server answers at ``display``: glfw and Qt abort the whole
    process (a failed C assertion) when none does, so ask Xlib first."""
    import ctypes
    import ctypes.util

    try:
        xlib = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    except OSError:
        raise NoDisplayError(f"DISPLAY={display}: the window needs libX11, which is not "
                             "installed") from None
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = xlib.XOpenDisplay(display.encode())
    if not handle:
        raise NoDisplayError(
            f"DISPLAY={display}: no X server answers there; start one, fix DISPLAY, or use "
            "`pywgsmoke render` for offscreen frames and videos")
    xlib.XCloseDisplay(handle)


def _is_macos() -> bool:
    import sys

    return sys.platform == "darwin"


def run(config, backend: str = "auto", size: tuple[int, int] = WINDOW_SIZE,
        gui: bool | None = None) -> int:
    """Open the window on ``config`` and run until it is closed.

    ``size``: the window's (width, height), logical px. ``gui``: the imgui panel (None: when
    imgui-bundle is installed; False: the title bar only). Returns the exit status (see
    :func:`run_loop`).
    """
    canvas, loop = open_window(config, backend=backend, size=size)
    SmokeApp(canvas, config, gui=gui)
    return run_loop(loop)


def run_loop(loop) -> int:
    """``loop.run()`` until the window closes: 0, or 128 + the signal (SIGINT, SIGTERM) that
    closed it, as the other commands exit (130 for Ctrl-C).

    rendercanvas replaces a Python SIGINT handler while its loop runs (and then closes the
    windows without saying why), so ours is installed from inside the running loop.
    """
    import signal

    from .stopping import SIGNALS, exit_code

    received: list[int] = []
    previous = {sig: signal.getsignal(sig) for sig in SIGNALS}

    def on_signal(signum, _frame):
        received.append(signum)
        loop.stop()

    def install():
        for sig in SIGNALS:
            signal.signal(sig, on_signal)

    loop.call_soon(install)
    try:
        loop.run()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return exit_code(received[0]) if received else 0


def notebook(scene=None, size: tuple[int, int] = NOTEBOOK_SIZE, gui: bool | None = None,
             device=None, max_fps: float = 30.0) -> SmokeApp:
    """The viewer in a Jupyter notebook: returns the :class:`SmokeApp`; show ``app.canvas``
    (the last expression of a cell) for the live widget.

    ``scene``: a scene file's path, a :class:`~pywgsmoke.scenefile.SceneConfig` or None (the
    default scene). ``size``: the widget's (width, height), logical px; frames follow the size
    the browser shows it at, and a snapshot taken before any browser has shown it has this size.
    ``app.snapshot()`` puts the current frame into the cell's output as a still image (kept in
    a saved notebook). Needs anywidget (``pip install "pywgsmoke[notebook]"``).
    """
    from . import scenefile

    try:
        import simplejpeg  # noqa: F401  (the widget's frames go to the browser as JPEG)
        from rendercanvas.anywidget import RenderCanvas
    except ImportError as exc:
        raise ImportError(f'the notebook widget needs anywidget and simplejpeg: pip install '
                          f'"pywgsmoke[notebook]" ({exc})') from None
    if isinstance(scene, scenefile.SceneConfig):
        config = scene
    elif scene is None:
        config = scenefile.default()
    else:
        config = scenefile.load(scene)
    width, height = (int(v) for v in size)
    if not (1 <= width <= 8192 and 1 <= height <= 8192):
        raise ValueError(f"size={tuple(size)}: width and height must be 1..8192 px")
    # The widget draws only while a browser shows it, at the size shown there; a snapshot
    # taken before any browser has (a notebook run headless) is drawn at this logical size.
    canvas = RenderCanvas(size=(width, height), title="pywgsmoke", update_mode="continuous",
                          max_fps=max_fps)
    return SmokeApp(canvas, config, device=device, gui=gui, size=(width, height))
