"""Every parameter is declared once: each field of each parameter class has a Spec, and what
the scene file, the panel and the messages show comes from it."""

import dataclasses

import pytest

from pywgsmoke import scenefile
from pywgsmoke.errors import ParameterError
from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.params import RenderParams
from pywgsmoke.render.scene import Scene
from pywgsmoke.sim.params import Emitter, SimParams
from pywgsmoke.spec import CHANGES, Params, param, scene_keys, specs

CLASSES = (SimParams, Emitter, RenderParams, Scene, OrbitCamera)


@pytest.mark.parametrize("cls", CLASSES, ids=[c.__name__ for c in CLASSES])
def test_every_field_has_a_spec(cls):
    got = specs(cls)
    assert list(got) == [f.name for f in dataclasses.fields(cls)]
    for name, spec in got.items():
        assert spec.doc and spec.unit, name
        assert spec.change in CHANGES
        if isinstance(spec.panel, tuple):
            lo, hi = spec.panel
            assert lo < hi
            # The slider stays inside what the field allows.
            assert spec.low is None or lo >= spec.low, name
            assert spec.high is None or hi <= spec.high, name


def test_a_field_without_a_spec_fails():
    @dataclasses.dataclass(frozen=True)
    class Loose(Params):
        good: float = param(1.0, doc="declared", unit="m")
        bare: float = 2.0

    with pytest.raises(TypeError, match="Loose.bare has no Spec"):
        Loose()


def test_ranges_come_from_the_spec_and_name_the_value_as_given():
    with pytest.raises(ParameterError, match=r"^slices=0: allowed range \[1, 512\]$") as info:
        RenderParams(slices=0)
    assert info.value.owner is RenderParams and info.value.field == "slices"
    assert info.value.reason == "allowed range [1, 512]"
    with pytest.raises(ParameterError, match=r"^dt=0.5: allowed range \(0, 0.1\]"):
        SimParams(dt=0.5)
    with pytest.raises(ParameterError, match=r"^gravity\[1\]=inf: must be finite"):
        SimParams(gravity=(0.0, float("inf"), 0.0))
    with pytest.raises(ParameterError, match="^shape='cone': allowed disc, sphere, box"):
        Emitter(shape="cone")


def test_one_copy_method_validates_again():
    for cls in CLASSES:
        value = cls()
        assert value.replace() == value
    with pytest.raises(ParameterError, match="ambient"):
        Scene().replace(ambient=-1.0)
    assert RenderParams().replace(slices=8).slices == 8


def test_scene_file_keys_and_help_come_from_the_specs():
    keys = {key for cls in (SimParams, RenderParams, Scene, OrbitCamera)
            for key in scene_keys(cls).values()}
    sections = scenefile._section_map()
    assert keys == {f"{s}.{k}" for s, names in sections.items() for k in names}
    assert scenefile.note("simulation.buoyancy").startswith("[dimensionless] b of the buoyancy")
    assert scenefile.HELP["render.slices"] == ("count", specs(RenderParams)["slices"].doc)
    assert scenefile.EMITTER_KEYS == tuple(f.name for f in dataclasses.fields(Emitter))


def test_a_scene_file_error_names_the_key_the_value_as_written_and_the_unit():
    with pytest.raises(scenefile.SceneError) as info:
        scenefile.parse({"render": {"slices": 0}}, "s.toml")
    assert str(info.value) == "s.toml: render.slices = 0: allowed range [1, 512] [count]"
    with pytest.raises(scenefile.SceneError) as info:
        scenefile.parse({"light": {"direction": [0, 0, 0]}}, "s.toml")
    assert str(info.value) == ("s.toml: light.direction = (0, 0, 0): has no direction "
                               "[dimensionless]")


def test_the_old_names_of_the_report_presets_warn_and_give_the_same():
    with pytest.warns(DeprecationWarning, match="report_model"):
        assert SimParams.seed_model(dt=0.004) == SimParams.report_model(dt=0.004)
    with pytest.warns(DeprecationWarning, match="report_look"):
        assert RenderParams.seed_look() == RenderParams.report_look()
    with pytest.warns(DeprecationWarning, match=r"Scene.report\(\)"):
        assert Scene.seed() == Scene.report()
    with pytest.warns(DeprecationWarning, match="replace"):
        assert RenderParams().with_(slices=8) == RenderParams(slices=8)
