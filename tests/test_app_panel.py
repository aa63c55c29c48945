"""The panel built from the parameters' declarations, without a GPU: which fields it shows,
with which widget, range and tooltip, and what it does with a value a field does not allow."""

from dataclasses import dataclass
from types import SimpleNamespace

import pytest

from pywgsmoke.app import panel
from pywgsmoke.errors import ParameterError
from pywgsmoke.render.params import RenderParams
from pywgsmoke.sim.params import SimParams
from pywgsmoke.spec import Params, param, specs


@dataclass(frozen=True)
class Knobs(Params):
    """Every kind of field the panel knows, and one it leaves off."""

    count: int = param(4, doc="how many", unit="count", low=1, high=64, panel=(1, 32))
    gain: float = param(1.0, doc="how much", unit="dB", low=0.0, low_open=True,
                        panel=(0.5, 2.0))
    level: float = param(0.5, doc="how high", unit="m", low=0.0, high=1.0, panel=(0.0, 1.0))
    push: tuple[float, float, float] = param((0.0, 0.0, 0.0), doc="which way", unit="N",
                                             low=-1.0, high=1.0, panel=(-2.0, 2.0))
    on: bool = param(True, doc="whether", unit="switch", panel=(0, 1))
    mode: str = param("a", doc="which one", unit="choice", choices=("a", "b"), panel=(0, 1))
    hidden: float = param(3.0, doc="not on the panel", unit="s")


@pytest.mark.parametrize("cls", [SimParams, RenderParams])
def test_the_panel_shows_each_declared_field_once_with_its_range(cls):
    declared = {name: spec for name, spec in specs(cls).items() if spec.panel is not None}
    controls = panel.widgets(cls)
    assert [w.name for w in controls] == list(declared)  # each once, in declaration order
    for w in controls:
        spec = declared[w.name]
        if isinstance(spec.panel, tuple):
            assert (w.low, w.high) == spec.panel
        else:  # a switch or a choice: no range
            assert spec.panel is True and w.kind in ("checkbox", "combo")
        assert w.spec is spec
        assert w.tooltip == f"{spec.doc} [{spec.unit}]"
        value = getattr(cls(), w.name)
        expected = {bool: "checkbox", int: "slider_int", float: "slider_float",
                    tuple: "slider_float3", str: "combo"}[type(value)]
        assert w.kind == expected


def test_the_slices_slider_follows_the_declaration_not_a_copy():
    (slices,) = [w for w in panel.widgets(RenderParams) if w.name == "slices"]
    assert (slices.kind, slices.low, slices.high) == ("slider_int", 1, 512)
    (buoyancy,) = [w for w in panel.widgets(SimParams) if w.name == "buoyancy"]
    assert buoyancy.low < 0  # the buoyancy may have either sign


def test_any_parameter_class_gets_its_widgets_from_its_types():
    controls = {w.name: w for w in panel.widgets(Knobs)}
    assert {name: w.kind for name, w in controls.items()} == {
        "count": "slider_int", "gain": "slider_float", "level": "slider_float",
        "push": "slider_float3", "on": "checkbox", "mode": "combo"}
    assert (controls["count"].low, controls["count"].high) == (1, 32)
    assert controls["gain"].tooltip == "how much [dB]"


def test_a_field_of_a_type_without_widget_is_refused():
    @dataclass(frozen=True)
    class Odd(Params):
        pair: tuple[float, float] = param((0.0, 0.0), doc="two", unit="m", panel=(0, 1))

    with pytest.raises(TypeError, match="pair: no panel widget"):
        panel.widgets(Odd)


class FakeImgui:
    """The imgui calls the panel makes: widgets answer from ``answers`` (name -> value the
    user gave; absent: untouched) and every call is recorded."""

    Cond_ = SimpleNamespace(once=1, appearing=2)
    TreeNodeFlags_ = SimpleNamespace(default_open=32)
    WindowFlags_ = SimpleNamespace(always_auto_resize=64)

    def __init__(self, answers=None):
        self.answers = answers or {}
        self.calls = []

    def _widget(self, kind, name, value, *rest):
        self.calls.append((kind, name, *rest))
        if name in self.answers:
            return True, self.answers[name]
        return False, value

    def slider_int(self, name, value, low, high):
        return self._widget("slider_int", name, value, low, high)

    def slider_float(self, name, value, low, high):
        return self._widget("slider_float", name, value, low, high)

    def slider_float3(self, name, value, low, high):
        assert isinstance(value, list)
        return self._widget("slider_float3", name, value, low, high)

    def checkbox(self, name, value):
        return self._widget("checkbox", name, value)

    def combo(self, name, index, items):
        return self._widget("combo", name, index, tuple(items))

    def set_item_tooltip(self, text):
        self.calls.append(("tooltip", text))

    def collapsing_header(self, name, flags=0):
        self.calls.append(("header", name))
        return True

    def begin(self, name, *args):
        self.calls.append(("begin", name))
        return True, True

    def button(self, label):
        return False

    def text_wrapped(self, text):
        self.calls.append(("error", text))

    def __getattr__(self, name):
        # Layout calls (positions, widths, text): nothing to answer.
        return lambda *args, **kw: None


def test_the_drawn_widgets_are_the_declared_ones_with_their_tooltips():
    imgui = FakeImgui()
    assert panel.draw_fields(imgui, Knobs(), panel.widgets(Knobs)) == {}
    assert imgui.calls == [
        ("slider_int", "count", 1, 32), ("tooltip", "how many [count]"),
        ("slider_float", "gain", 0.5, 2.0), ("tooltip", "how much [dB]"),
        ("slider_float", "level", 0.0, 1.0), ("tooltip", "how high [m]"),
        ("slider_float3", "push", -2.0, 2.0), ("tooltip", "which way [N]"),
        ("checkbox", "on"), ("tooltip", "whether [switch]"),
        ("combo", "mode", ("a", "b")), ("tooltip", "which one [choice]")]


def test_a_value_outside_the_field_is_clamped_or_not_taken():
    controls = panel.widgets(Knobs)
    given = {"count": 50, "gain": 0.0, "level": 1.5, "push": [1.5, 0.25, -2.0], "on": False,
             "mode": 1}
    changes = panel.draw_fields(FakeImgui(given), Knobs(), controls)
    # Clamped onto a closed bound; at an open bound (gain > 0) there is no nearest value.
    assert changes == {"count": 50, "level": 1.0, "push": (1.0, 0.25, -1.0), "on": False,
                       "mode": "b"}
    Knobs().replace(**changes)  # all allowed
    assert panel.draw_fields(FakeImgui({"count": 80, "gain": float("nan")}), Knobs(),
                             controls) == {"count": 64}
    # A slider the user did not move changes nothing, nor does one moved to the same value.
    assert panel.draw_fields(FakeImgui({"level": 0.5}), Knobs(), controls) == {}


def test_the_stiffness_slider_cannot_make_a_bad_simulation():
    controls = panel.widgets(SimParams)
    for typed in (0.0, -3.0, float("inf")):
        assert panel.draw_fields(FakeImgui({"stiffness": typed}), SimParams(), controls) == {}
    changes = panel.draw_fields(FakeImgui({"viscosity": -0.5, "stiffness": 7.0}), SimParams(),
                                controls)
    assert changes == {"viscosity": 0.0, "stiffness": 7.0}
    SimParams().replace(**changes)


class FakeApp:
    """What the panel reads and calls on a SmokeApp."""

    def __init__(self, refuse=False):
        from pywgsmoke.render.composite import VIEWS

        self.canvas = SimpleNamespace(get_logical_size=lambda: (1280.0, 720.0))
        self.fps, self.alive, self.paused, self.speed = 30.0, 100, False, 1.0
        self.pass_ms = {}
        self.sim = SimpleNamespace(params=SimParams(), time=0.0)
        self.sim_params = SimParams()
        self.render_params = RenderParams()
        self.view = VIEWS[-1]
        self.show_help = False
        self.refuse = refuse
        self.changed = []

    def set_sim_params(self, **changes):
        if self.refuse:
            raise ParameterError("emit_rate=5.0: refused")
        self.changed.append(("sim", changes))

    def set_render_params(self, **changes):
        self.changed.append(("render", changes))


def test_the_panel_draws_both_sections_from_the_declarations_and_every_view():
    from pywgsmoke.render.composite import VIEWS

    app = FakeApp()
    imgui = FakeImgui({"emit_rate": 500.0, "slices": 600})
    panel.Panel(app, imgui).draw()
    drawn = [c[1] for c in imgui.calls if c[0] in panel.KINDS]
    assert drawn == [*(w.name for w in panel.widgets(SimParams)),
                     *(w.name for w in panel.widgets(RenderParams)), "view", "keys (h)"]
    assert ("combo", "view", VIEWS) in imgui.calls
    assert app.changed == [("sim", {"emit_rate": 500.0}), ("render", {"slices": 512})]


def test_a_change_the_parameters_refuse_is_shown_not_raised():
    app = FakeApp(refuse=True)
    imgui = FakeImgui({"emit_rate": 5.0})
    shown = panel.Panel(app, imgui)
    shown.draw()
    assert shown.error == "emit_rate=5.0: refused"
    assert ("error", "emit_rate=5.0: refused") in imgui.calls


def test_a_press_on_the_panel_is_the_panels():
    # The windows drawn last frame own the pointer there: a slider's drag must not also orbit
    # the camera behind it.
    imgui = FakeImgui()
    imgui.get_window_pos = lambda: SimpleNamespace(x=10.0, y=10.0)
    imgui.get_window_size = lambda: SimpleNamespace(x=330.0, y=600.0)
    shown = panel.Panel(FakeApp(), imgui)
    assert not shown.covers(50.0, 50.0)  # nothing drawn yet
    shown.draw()
    assert shown.covers(50.0, 50.0) and shown.covers(339.0, 609.0)
    assert not shown.covers(340.0, 50.0) and not shown.covers(50.0, 610.0)
