"""The imgui panel beside the picture: the figures, the physics and rendering sliders, the
view, the buttons, and a window of the keys.
"""

from __future__ import annotations

#: Below this canvas width (logical px) the panel is narrower and starts with its sections
#: closed, so it leaves most of a notebook-sized view free.
COMPACT_WIDTH = 900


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
        self.app = app
        self.imgui = imgui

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
        # Sliders share the row with their label; keep the label readable on a narrow panel.
        imgui.push_item_width(width * (0.5 if small else 0.55))
        imgui.text(f"{app.fps:.1f} FPS, {app.alive} particles")
        imgui.text(f"{'paused' if app.paused else f'x{app.speed:.2f} real time'}, "
                   f"t = {app.sim.time:.2f} s")
        if app.pass_ms and imgui.collapsing_header("GPU ms per pass"):
            for name, ms in app.pass_ms.items():
                imgui.text(f"{name:24s} {ms:7.3f}")
        if imgui.collapsing_header("Physics", section):
            p = app.sim.params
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
                app.set_sim_params(**changes)
        if imgui.collapsing_header("Rendering", section):
            r = app.render_params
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
                app.set_render_params(**changes)
            moved, current = imgui.combo("view", VIEWS.index(app.view), list(VIEWS))
            if moved:
                app.view = VIEWS[current]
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

    def _keys_window(self, x: float) -> None:
        from .keys import HELP_ROWS

        imgui, app = self.imgui, self.app
        # Its own window beside the panel, sized to the table: never scrolled, whatever the
        # panel has open; its close button or h hides it.
        imgui.set_next_window_pos((x, 10), imgui.Cond_.appearing)
        expanded, keep = imgui.begin("Keys", True, imgui.WindowFlags_.always_auto_resize)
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
