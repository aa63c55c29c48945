"""The desktop window: the simulation live, an orbit camera, keys, an overlay and a panel.

:class:`SmokeApp` holds the viewer's state and logic and works on any rendercanvas canvas
(a glfw or Qt window, or the offscreen canvas the tests drive with injected events).

Controls: drag to orbit; right-drag or shift-drag to pan; wheel to zoom. Keys: space pause,
s single step (while paused), r reset, arrows move the sun, [ and ] fewer / more slices,
v (or 1-4) the view: final image, shadow map, light buffer, occlusion image; h help;
Escape closes the window.
"""

from __future__ import annotations

import dataclasses
import math
import time

VIEWS = ("final", "shadow_map", "light_buffer", "occlusion")

HELP = (
    "drag: orbit   right/shift-drag: pan   wheel: zoom\n"
    "space: pause   s: step   r: reset   arrows: sun   [ ]: slices\n"
    "v or 1-4: view (final, shadow map, light buffer, occlusion)   h: help   Esc: quit"
)

#: Most simulated seconds one frame may advance: a slow machine runs slower than real time
#: instead of spiralling into ever longer frames.
MAX_SIM_PER_FRAME = 0.05


class NoDisplayError(RuntimeError):
    """No window system is available."""


class SmokeApp:
    """The interactive viewer on ``canvas``.

    ``config``: a :class:`pywgsmoke.scenefile.SceneConfig`. ``clock``: seconds (monotonic); the
    tests pass a fake one so time is deterministic. ``gui``: use the imgui panel when
    imgui-bundle is installed (None: when available).
    """

    def __init__(self, canvas, config, device=None, clock=time.perf_counter, gui=None):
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
        self.renderer = Renderer(self.device, (max(width, 1), max(height, 1)), self.scene,
                                 self.render_params)
        self.timer = FrameTimer(self.device)
        self.paused = False
        self.step_once = False
        self.view = "final"
        self.show_help = False
        self.fps = 0.0
        self.speed = 1.0  # simulated seconds per wall second, last frame
        self.pass_ms: dict[str, float] = {}
        self.alive = 0  # living particles, as of the last timed frame
        self.frames = 0
        self._last_time = None
        self._drag = None  # (mode, x, y) while a button is held
        self._fps_frames, self._fps_since = 0, clock()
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
            shift = "Shift" in event.get("modifiers", ())
            mode = "pan" if event.get("button") == 2 or shift else "orbit"
            if event.get("button") in (1, 2):
                self._drag = (mode, event["x"], event["y"])
        elif kind == "pointer_up":
            self._drag = None
        elif kind == "pointer_move" and self._drag is not None:
            mode, x0, y0 = self._drag
            dx, dy = event["x"] - x0, event["y"] - y0
            self._drag = (mode, event["x"], event["y"])
            if mode == "orbit":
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
            self.show_help = not self.show_help
        elif key == "Escape":
            self.canvas.close()

    # ----------------------------------------------------------------------------------------
    # Changes

    def reset(self) -> None:
        self.sim.reset()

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
        self.scene = self.scene.with_(**changes).validated()
        self.renderer.set_scene(self.scene)

    def set_render_params(self, **changes) -> None:
        """New render parameters (validated). The renderer takes them in place; one that sizes
        a texture (Renderer.SIZED) makes a new renderer."""
        from .render.renderer import Renderer

        params = self.render_params.with_(**changes)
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
        if seconds > 0:
            self.sim.advance(seconds)
        self.speed = seconds / elapsed if elapsed > 0 else 1.0

    def draw(self) -> None:
        self.advance()
        texture = self.context.get_current_texture()
        timed = self.frames % 30 == 0
        if timed:
            self.timer.begin()
        self.renderer.view = self.view
        self.renderer.render(self.sim, self.camera, target=texture,
                             timer=self.timer if timed else None)
        if timed:
            # Readbacks wait for the GPU: the overlay's figures refresh every 30th frame only.
            self.pass_ms = self.timer.read()
            self.alive = self.sim.alive_count
        if self.gui is not None:
            self.gui.render()
        self.frames += 1
        self._fps_frames += 1
        now = self.clock()
        if now - self._fps_since >= 1.0:
            self.fps = self._fps_frames / (now - self._fps_since)
            self._fps_frames, self._fps_since = 0, now
            self.canvas.set_title(self.title())

    def title(self) -> str:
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

    def _panel(self) -> None:
        imgui = self._imgui
        imgui.set_next_window_pos((10, 10), imgui.Cond_.once)
        imgui.set_next_window_size((330, 0), imgui.Cond_.once)
        imgui.begin("pywgsmoke")
        imgui.text(f"{self.fps:.1f} FPS, {self.alive} particles")
        imgui.text(f"{'paused' if self.paused else f'x{self.speed:.2f} real time'}, "
                   f"t = {self.sim.time:.2f} s")
        if self.pass_ms and imgui.collapsing_header("GPU ms per pass"):
            for name, ms in self.pass_ms.items():
                imgui.text(f"{name:24s} {ms:7.3f}")
        if imgui.collapsing_header("Physics", imgui.TreeNodeFlags_.default_open):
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
        if imgui.collapsing_header("Rendering", imgui.TreeNodeFlags_.default_open):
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
        if self.show_help:
            imgui.text_wrapped(HELP)
        imgui.end()


def open_window(config, title: str = "pywgsmoke", backend: str = "auto"):
    """Create the window canvas; NoDisplayError without a display.

    ``backend``: "glfw", "qt" (PySide6, PyQt6, ...) or "auto": rendercanvas's choice, glfw when
    it is installed, else a Qt binding (RENDERCANVAS_BACKEND also selects one).
    """
    import os

    if backend != "auto":
        os.environ["RENDERCANVAS_BACKEND"] = backend
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and \
            os.name == "posix" and not _is_macos():
        raise NoDisplayError(
            "no display: the window needs a desktop session; use `pywgsmoke render` for "
            "offscreen frames and videos")
    if os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and \
            os.name == "posix" and not _is_macos():
        check_x_display(os.environ["DISPLAY"])
    from rendercanvas.auto import RenderCanvas, loop

    canvas = RenderCanvas(size=(1280, 720), title=title, update_mode="continuous",
                          max_fps=120)
    return canvas, loop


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


def run(config, backend: str = "auto") -> int:
    """Open the window on ``config`` and run until it is closed; returns the exit status (see
    :func:`run_loop`)."""
    canvas, loop = open_window(config, backend=backend)
    SmokeApp(canvas, config)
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
