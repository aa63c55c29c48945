"""The imgui panel beside the picture: the figures, the parameters declared for it, the view,
the buttons, and a window of the keys.

Which parameters show, their slider ranges and their tooltips come from the parameters'
declarations (:mod:`pywgsmoke.spec`): every field of SimParams ("Physics") and RenderParams
("Rendering") whose Spec has a ``panel`` range, with the widget its type calls for.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass

from ..errors import ParameterError
from ..spec import Spec, specs

#: Below this canvas width (logical px) the panel is narrower and starts with its sections
#: closed, so it leaves most of a notebook-sized view free.
COMPACT_WIDTH = 900

#: The widgets a field can have (imgui function names): choices give a combo, a bool a
#: checkbox, an int or a float a slider, three floats a slider of three.
KINDS = ("combo", "checkbox", "slider_int", "slider_float", "slider_float3")


@dataclass(frozen=True)
class Widget:
    """One field's control on the panel. ``name``: the field, also the label. ``kind``: one
    of KINDS. ``low``/``high``: the slider's range, in the field's unit (Spec.panel).
    ``tooltip``: the field's doc and unit. ``spec``: what the field allows."""

    name: str
    kind: str
    low: float
    high: float
    tooltip: str
    spec: Spec


def widget_kind(name: str, hint, spec: Spec) -> str:
    """The widget (one of KINDS) of field ``name`` annotated ``hint``."""
    if spec.choices:
        return "combo"
    if hint is bool:
        return "checkbox"
    if hint is int:
        return "slider_int"
    if hint is float:
        return "slider_float"
    if typing.get_origin(hint) is tuple and typing.get_args(hint) == (float, float, float):
        return "slider_float3"
    raise TypeError(f"{name}: no panel widget for a field of type {hint}")


def widgets(cls) -> tuple[Widget, ...]:
    """The panel's controls for parameter class ``cls``: its fields with a panel range, in
    declaration order."""
    hints = typing.get_type_hints(cls)
    out = []
    for name, spec in specs(cls).items():
        if spec.panel is None:
            continue
        # A switch or a choice is on the panel with panel=True, and has no range.
        low, high = spec.panel if isinstance(spec.panel, tuple) else (0.0, 0.0)
        out.append(Widget(name, widget_kind(name, hints[name], spec), low, high,
                          f"{spec.doc} [{spec.unit}]", spec))
    return tuple(out)


def draw_widget(imgui, widget: Widget, value):
    """Draw ``widget`` showing ``value`` (the field's current value) with its tooltip:
    (moved, the value it gives)."""
    name = widget.name
    if widget.kind == "combo":
        choices = list(widget.spec.choices)
        moved, index = imgui.combo(name, choices.index(value), choices)
        new = choices[index]
    elif widget.kind == "checkbox":
        moved, new = imgui.checkbox(name, value)
    elif widget.kind == "slider_int":
        moved, new = imgui.slider_int(name, value, int(widget.low), int(widget.high))
    elif widget.kind == "slider_float":
        moved, new = imgui.slider_float(name, value, widget.low, widget.high)
    else:
        moved, new = imgui.slider_float3(name, list(value), widget.low, widget.high)
        new = tuple(new)
    imgui.set_item_tooltip(widget.tooltip)
    return moved, new


def draw_fields(imgui, params, controls) -> dict:
    """Draw ``controls`` (Widgets) for the fields of ``params``: the changes the user made,
    field -> value, each within what its Spec allows."""
    changes = {}
    for widget in controls:
        value = getattr(params, widget.name)
        moved, new = draw_widget(imgui, widget, value)
        if moved:
            # A slider's ctrl-click entry takes any number typed: keep what the field allows.
            new = widget.spec.nearest(new)
            if new is not None and new != value:
                changes[widget.name] = new
    return changes


def compact(canvas) -> bool:
    """Whether ``canvas`` is small (a notebook's): a narrow panel, its sections closed."""
    return canvas.get_logical_size()[0] < COMPACT_WIDTH


def panel_width(canvas) -> float:
    """The panel's width on ``canvas``, logical px."""
    return 230.0 if compact(canvas) else 330.0


class Panel:
    """The panel of ``app`` (a :class:`~pywgsmoke.app.viewer.SmokeApp`): it shows the app's
    figures and parameters each frame and changes them through the app's methods."""

    def __init__(self, app, imgui):
        from ..render.params import RenderParams
        from ..sim.params import SimParams

        self.app = app
        self.imgui = imgui
        self.physics = widgets(SimParams)
        self.rendering = widgets(RenderParams)
        #: The last change the parameters refused (a rule between fields), shown until the
        #: next change is taken.
        self.error: str | None = None
        #: The panel's windows as the last frame drew them: (x0, y0, x1, y1) logical px each.
        self.rects: tuple[tuple[float, float, float, float], ...] = ()
        self._drawn: list[tuple[float, float, float, float]] = []

    def covers(self, x: float, y: float) -> bool:
        """Whether the point (logical px) lies on one of the panel's windows: a press or a
        wheel there is the panel's (a slider dragged), not the camera's or a sphere's."""
        return any(x0 <= x < x1 and y0 <= y < y1 for x0, y0, x1, y1 in self.rects)

    def _remember_window(self) -> None:
        """Where the window just begun lies (logical px)."""
        pos, size = self.imgui.get_window_pos(), self.imgui.get_window_size()
        if pos is not None and size is not None:
            self._drawn.append((pos.x, pos.y, pos.x + size.x, pos.y + size.y))

    def _apply(self, setter, changes: dict) -> None:
        if not changes:
            return
        try:
            setter(**changes)
        except ParameterError as exc:
            self.error = str(exc)
        else:
            self.error = None

    def draw(self) -> None:
        """The panel's frame (ImguiRenderer's gui function)."""
        from .keys import VIEWS

        imgui, app = self.imgui, self.app
        small = compact(app.canvas)
        width = panel_width(app.canvas)
        height = max(app.canvas.get_logical_size()[1] - 20.0, 50.0)
        imgui.set_next_window_pos((10, 10), imgui.Cond_.once)
        # A fixed width and a height that follows the open sections, up to the canvas.
        imgui.set_next_window_size_constraints((width, 0.0), (width, height))
        section = 0 if small else imgui.TreeNodeFlags_.default_open
        imgui.begin("pywgsmoke", None, imgui.WindowFlags_.always_auto_resize)
        self._drawn = []
        self._remember_window()
        # Sliders share the row with their label; keep the label readable on a narrow panel.
        imgui.push_item_width(width * (0.5 if small else 0.55))
        imgui.text(f"{app.fps:.1f} FPS, {app.alive} particles")
        imgui.text(f"{'paused' if app.paused else f'x{app.speed:.2f} real time'}, "
                   f"t = {app.sim.time:.2f} s")
        if app.pass_ms and imgui.collapsing_header("GPU ms per pass"):
            for name, ms in app.pass_ms.items():
                imgui.text(f"{name:24s} {ms:7.3f}")
        if imgui.collapsing_header("Physics", section):
            self._apply(app.set_sim_params, draw_fields(imgui, app.sim_params, self.physics))
        if imgui.collapsing_header("Rendering", section):
            self._apply(app.set_render_params,
                        draw_fields(imgui, app.render_params, self.rendering))
            moved, current = imgui.combo("view", VIEWS.index(app.view), list(VIEWS))
            if moved:
                app.view = VIEWS[current]
        if self.error:
            imgui.text_wrapped(self.error)
        if imgui.button("pause" if not app.paused else "resume"):
            app.paused = not app.paused
        imgui.same_line()
        if imgui.button("step"):
            app.handle_key("s")
        imgui.same_line()
        if imgui.button("reset"):
            app.reset()
        imgui.same_line()
        if imgui.button("camera"):
            app.reset_camera()
        _, app.show_help = imgui.checkbox("keys (h)", app.show_help)
        imgui.pop_item_width()
        imgui.end()
        if app.show_help:
            self._keys_window(10.0 + width + 10.0)
        self.rects = tuple(self._drawn)

    def _keys_window(self, x: float) -> None:
        from .keys import HELP_ROWS

        imgui, app = self.imgui, self.app
        # Its own window beside the panel, sized to the table: never scrolled, whatever the
        # panel has open; its close button or h hides it.
        imgui.set_next_window_pos((x, 10), imgui.Cond_.appearing)
        expanded, keep = imgui.begin("Keys", True, imgui.WindowFlags_.always_auto_resize)
        self._remember_window()
        if expanded and imgui.begin_table("keys", 2):
            # Wrap the longer actions so the window ends inside a narrow canvas; a fixed wrap
            # position, since an auto-resized window has no width of its own to wrap at.
            key_width = imgui.calc_text_size("right-drag").x
            room = app.canvas.get_logical_size()[0] - x - key_width - 50.0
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
        app.show_help = bool(keep)


def open_panel(app, required: bool):
    """(ImguiRenderer, Panel) drawing ``app``'s panel over its canvas, or None when
    imgui-bundle is not installed (ImportError instead when ``required``)."""
    try:
        from imgui_bundle import imgui
        from wgpu.utils.imgui import ImguiRenderer
    except ImportError:
        if required:
            raise
        return None
    renderer = ImguiRenderer(app.device, app.canvas, render_target_format=app.format)
    panel = Panel(app, imgui)
    renderer.set_gui(panel.draw)
    return renderer, panel
