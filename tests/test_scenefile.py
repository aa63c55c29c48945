"""Scene files: every section's bad values and unknown keys are named; examples load."""

import tomllib
from pathlib import Path

import pytest
from test_cli import run_cli_here

from pywgsmoke import scenefile
from pywgsmoke.scenefile import SceneError

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.toml"))


def parse(text):
    return scenefile.parse(tomllib.loads(text), "s.toml")


def test_dump_round_trips_to_the_default():
    config = parse(scenefile.dump())
    default = scenefile.default()
    assert config.sim == default.sim
    assert config.scene == default.scene
    assert config.render == default.render
    assert config.camera == default.camera


def test_a_file_changes_only_what_it_names():
    config = parse("[emitter]\nrate = 100.0\n[render]\nslices = 48\n")
    default = scenefile.default()
    assert config.sim.emit_rate == 100.0 and config.render.slices == 48
    assert config.sim.replace(emit_rate=default.sim.emit_rate) == default.sim


def test_spheres_reach_the_simulation():
    config = parse("[[spheres]]\ncenter = [0.1, 0.5, 0.0]\nradius = 0.2\n")
    assert config.sim.spheres == (((0.1, 0.5, 0.0), 0.2),)


BAD = [
    ("[simulation]\nsmoothing_radius = 0.0", "simulation.smoothing_radius", "0.0"),
    ("[simulation]\nmax_particles = -4", "simulation.max_particles", "-4"),
    ("[simulation]\nviscositty = 0.1", "simulation.viscositty: unknown key", None),
    ("[simulation]\nopen_top = true", "simulation.open_top = true: no key now: simulation.walls",
     None),
    ("[emitter]\nrate = -5", "emitter.rate", "-5"),
    ("[emitter]\nradius = 0", "emitter.radius", "0"),
    ("[emitter]\ncolour = 1", "emitter.colour: unknown key", None),
    ("[wind]\nforce = [1, 2]", "wind.force", "(1, 2)"),
    ("[wind]\nspeed = 2", "wind.speed: unknown key", None),
    ("[[spheres]]\ncenter = [0, 0.5, 0]\nradius = -1", "spheres[0].radius", "-1"),
    ("[[spheres]]\ncenter = [0, 0.5, 0]\nradius = 0.1\ncolor = 2", "spheres[0].color", None),
    ("[[spheres]]\nradius = 0.1", "spheres[0]: needs both", None),
    ("[light]\ndirection = [0, 0, 0]", "light.direction", "(0, 0, 0)"),
    ("[light]\ncolor = [2, 1, 1]", "light.color", "(2, 1, 1)"),
    ("[light]\nbrightness = 1", "light.brightness: unknown key", None),
    ("[materials]\nground = [0.5, 0.5]", "materials.ground", None),
    ("[camera]\nfov = 500", "camera.fov", "500"),
    ("[camera]\nzoom = 2", "camera.zoom: unknown key", None),
    ("[render]\nslices = 0", "render.slices", "0"),
    ("[render]\nslices = 513", "render.slices", "513"),
    ("[render]\nexposure = -1", "render.exposure", "-1"),
    ("[render]\nblur = 2", "render.blur: unknown key", None),
    ("[weather]\nrain = true", "[weather]: unknown section", None),
    ("[[emitters]]\nrate = -5", "emitters[0].rate = -5: allowed range", "particles/s"),
    ("[[emitters]]\nlifetime = 2.0\nlifetime_jitter = 3.0", "emitters[0].lifetime_jitter = 3.0",
     "must be below lifetime"),
    ("[[emitters]]\nshape = \"cone\"", "emitters[0].shape = 'cone'", "allowed disc"),
]


@pytest.mark.parametrize("text,key,value", BAD, ids=[b[1] for b in BAD])
def test_bad_scene_names_key_and_value(text, key, value):
    with pytest.raises(SceneError) as info:
        parse(text)
    message = str(info.value)
    assert message.startswith("s.toml: ")
    assert key in message
    if value is not None:
        assert value in message
    assert "\n" not in message


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(SceneError, match="scene file not found"):
        scenefile.load(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[emitter\n")
    with pytest.raises(SceneError, match="not valid TOML"):
        scenefile.load(bad)


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_examples_load(path):
    config = scenefile.load(path)
    assert config.sim.max_particles > 0


def test_examples_exist():
    assert len(EXAMPLES) >= 3


def test_cli_scene_dump_and_check(tmp_path):
    r = run_cli_here("scene", "--dump")
    assert r.returncode == 0 and r.stdout.startswith("# pywgsmoke scene")
    path = tmp_path / "s.toml"
    path.write_text(r.stdout)
    r = run_cli_here("scene", "--check", str(path))
    assert r.returncode == 0, r.stderr
    path.write_text("[render]\nslices = 0\n")
    r = run_cli_here("scene", "--check", str(path))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "render.slices" in lines[0]


def test_default_example_is_the_current_dump():
    path = Path(__file__).parent.parent / "examples" / "default.toml"
    assert path.read_text() == scenefile.dump(), "regenerate: pywgsmoke scene --dump"


def test_dump_gives_every_key_a_unit():
    import re

    keys = [f"{section}.{key}" for section, names in scenefile._section_map().items()
            for key in names] + ["spheres.center", "spheres.radius", "spheres.path"] + [
        f"emitters.{key}" for key in scenefile.EMITTER_KEYS]
    assert set(keys) == set(scenefile.HELP)  # none missing, none left from a renamed key
    for key in keys:
        unit, meaning = scenefile.HELP[key]
        assert unit.strip() and meaning.strip(), key
    for angle in ("camera.yaw", "camera.pitch", "camera.fov", "light.sun_angular_radius"):
        assert scenefile.HELP[angle][0] == "degrees"
    lines = [line for line in scenefile.dump().splitlines()
             if "=" in line and not line.startswith("# pywgsmoke")]
    assert len(lines) >= len(keys) - len(scenefile.EMITTER_KEYS)  # the default has no [[emitters]]
    for line in lines:
        assert re.search(r"  # \[[^\]]+\] \S", line), line


def test_report_example_is_the_report_model():
    from pywgsmoke import SimParams

    root = Path(__file__).resolve().parents[1]
    config = scenefile.load(root / "examples" / "report.toml")
    assert config.sim == SimParams.report_model()
    assert config.sim != SimParams()
