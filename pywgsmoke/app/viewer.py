"""The viewer: :class:`SmokeApp`, the simulation live on a canvas with an orbit camera, keys,
the title and a panel; :func:`notebook`, the viewer as a Jupyter widget.

:class:`SmokeApp` works on any rendercanvas canvas (a glfw or Qt window from
:func:`~pywgsmoke.app.backends.open_window`, a Jupyter widget from :func:`notebook`, or the
offscreen canvas the tests drive with injected events). It runs the frame (advance, draw,
figures, title); the pointer's geometry is :mod:`~pywgsmoke.app.interaction`'s, the panel
:mod:`~pywgsmoke.app.panel`'s and the keys' help :mod:`~pywgsmoke.app.keys`'.
"""

from __future__ import annotations

import dataclasses
import math
import time

from ..render.params import RenderParams
from ..spec import specs
from . import interaction
from .interaction import Drag
from .keys import HELP, HELP_TITLE, SUN_TURNS, view_for_key

#: Wall seconds between refreshes of the figures in the title and the panel (FPS, particle
#: count, GPU ms): each refresh waits for the GPU, so not every frame, but often enough to
#: follow a slow adapter (at 3 FPS a frame count would leave them stale for many seconds).
STATS_INTERVAL = 1.0

#: Most simulated seconds one frame may advance: a slow machine runs slower than real time
#: instead of spiralling into ever longer frames.
MAX_SIM_PER_FRAME = 0.05

#: A notebook widget's size until the browser reports the one it shows, logical px.
NOTEBOOK_SIZE = (640, 360)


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
        from .. import gpu
        from ..gpu import FrameTimer
        from ..render.renderer import Renderer
        from ..sim import Simulation

        self.canvas = canvas
        self.config = config
        self.device = device or gpu.get_device()
        self.clock = clock
        self.camera = dataclasses.replace(config.camera)
        self.scene = config.scene
        self.render_params = config.render
        #: The simulation's parameters as the scene writes them, before the adapter's
        #: resolution (SimParams.resolved): what the panel shows and changes.
        self.sim_params = config.sim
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
        self._drag: Drag | None = None  # while a button is held
        self._grab: interaction.Grab | None = None  # the sphere dragged
        self._sphere_target = None  # where the cursor has the dragged sphere, world m
        self._fps_frames = 0  # frames drawn since the last refresh
        #: The imgui renderer and the panel it draws (None without the panel).
        self.gui = self.panel = None
        if gui is not False:
            from .panel import open_panel

            opened = open_panel(self, required=gui is True)
            if opened is not None:
                self.gui, self.panel = opened
        canvas.add_event_handler(self.handle_event, "pointer_down", "pointer_move",
                                 "pointer_up", "wheel", "key_down")
        canvas.request_draw(self.draw)

    # ----------------------------------------------------------------------------------------
    # Input

    @property
    def view_size(self) -> tuple[float, float]:
        """The canvas's (width, height), logical px: the space pointer events are in."""
        return self.canvas.get_logical_size()

    def handle_event(self, event: dict) -> None:
        kind = event["event_type"]
        if kind in ("pointer_down", "wheel") and self._on_panel(event):
            return  # the panel's: its slider or its scroll, not the camera's
        if kind == "pointer_down":
            x, y = event["x"], event["y"]
            mode = interaction.drag_mode(event.get("button"), event.get("modifiers", ()))
            if mode == "fan":
                self._drag = Drag(mode, x, y)
                self.aim_fan(x, y)
            elif mode == "sphere":
                picked = self.pick_sphere(x, y)
                if picked is not None:
                    self._drag = Drag(mode, x, y)
                    self._grab = picked
            elif mode is not None:
                self._drag = Drag(mode, x, y)
        elif kind == "pointer_up":
            if self._drag is not None and self._drag.mode == "fan":
                self.sim.set_fan()
            if self._drag is not None and self._drag.mode == "sphere":
                self.release_sphere()
            self._drag = None
        elif kind == "pointer_move" and self._drag is not None:
            x, y = event["x"], event["y"]
            dx, dy = self._drag.move_to(x, y)
            if self._drag.mode == "fan":
                self.aim_fan(x, y)
            elif self._drag.mode == "sphere":
                self.drag_sphere(x, y)
            elif self._drag.mode == "orbit":
                interaction.orbit_drag(self.camera, dx, dy)
            else:
                interaction.pan_drag(self.camera, dx, dy, self.view_size[1])
        elif kind == "wheel":
            interaction.wheel_zoom(self.camera, event.get("dy", 0.0))
        elif kind == "key_down":
            self.handle_key(event["key"])

    def _on_panel(self, event: dict) -> bool:
        return (self.panel is not None and "x" in event and "y" in event
                and self.panel.covers(event["x"], event["y"]))

    def handle_key(self, key: str) -> None:
        view = view_for_key(key, self.view)
        if view is not None:
            self.view = view
        elif key == " ":
            self.paused = not self.paused
        elif key == "s":
            self.paused = True
            self.step_once = True
        elif key == "r":
            self.reset()
        elif key == "c":
            self.reset_camera()
        elif key in SUN_TURNS:
            self.move_light(*SUN_TURNS[key])
        elif key in ("[", "]"):
            slices = self.render_params.slices
            slices = slices // 2 if key == "[" else slices * 2
            self.set_render_params(slices=specs(RenderParams)["slices"].nearest(slices))
        elif key == "h":
            self.toggle_help()
        elif key == "Escape":
            self.canvas.close()

    # ----------------------------------------------------------------------------------------
    # Pushing the smoke around

    def pick_sphere(self, x: float, y: float) -> interaction.Grab | None:
        """(index, depth along the view axis, m) of the nearest sphere under (x, y), or None."""
        return interaction.pick_sphere(self.camera, self.view_size, x, y, self.sim.spheres)

    def drag_sphere(self, x: float, y: float) -> None:
        """The grabbed sphere to the point under (x, y), at its depth from the camera, kept in
        the box; it moves there over the next frame (advance)."""
        p = self.sim.params
        point = interaction.drag_point(self.camera, self.view_size, x, y, self._grab.depth)
        radius = p.spheres[self._grab.index][1]
        self._sphere_target = interaction.inside_box(point, radius, p.domain_min,
                                                     p.domain_max)

    def release_sphere(self) -> None:
        """The dragged sphere stays where it is, at rest."""
        i = self._grab.index
        self.sim.move_sphere(i, self.sim.spheres[i][0], (0.0, 0.0, 0.0))
        self._grab = self._sphere_target = None

    def aim_fan(self, x: float, y: float) -> None:
        """A fan at the camera blowing along the ray through (x, y) (interaction.aim_fan)."""
        fan = interaction.aim_fan(self.camera, self.view_size, x, y)
        self.sim.set_fan(fan.position, fan.velocity, radius=fan.radius, length=fan.length)

    def _move_grabbed_sphere(self, seconds: float) -> None:
        """Move the dragged sphere to where the cursor has it, at the speed that takes it
        there in this frame's simulated ``seconds`` (at most MAX_SPHERE_SPEED)."""
        if self._grab is None or self._sphere_target is None:
            return
        i = self._grab.index
        moved = interaction.sphere_step(self.sim.spheres[i][0], self._sphere_target, seconds)
        if moved is not None:
            self.sim.move_sphere(i, *moved)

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
        self.scene = self.scene.replace(**changes)
        self.renderer.set_scene(self.scene)

    def set_render_params(self, **changes) -> None:
        """New render parameters (validated). The renderer takes them in place; one that sizes
        a texture (Renderer.SIZED) makes a new renderer."""
        from ..render.renderer import Renderer

        params = self.render_params.replace(**changes)
        if params == self.render_params:
            return
        self.render_params = params
        if not self.renderer.set_params(params):
            self.renderer = Renderer(self.device, self.renderer.size, self.scene, params)

    def set_sim_params(self, **changes) -> None:
        """Physics changes take effect at the next step (the particles stay). ``changes`` are
        in the scene's terms (``sim_params``): the simulation runs them at its resolution, so
        an emission rate is the scene's, not its r^3 times."""
        params = self.sim_params.replace(**changes)
        self.sim.set_params(params)
        self.sim_params = params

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
    from .. import scenefile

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
