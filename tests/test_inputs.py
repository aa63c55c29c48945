"""Strict inputs: every parameter's type, set_particles' ranges, the frame rate, the small
options; and the command line turns only user errors into one line."""

import dataclasses
import math
import subprocess
import sys
import tomllib
import typing

import numpy as np
import pytest
from test_cli import run_cli

from pywgsmoke import SimParams, Simulation, cli, scenefile
from pywgsmoke.errors import ParameterError
from pywgsmoke.render.params import RenderParams
from pywgsmoke.scenefile import SceneError
from pywgsmoke.sim.params import MAX_SEED, Bursts, Emitter, Emitters, Path, Spheres, Vec3
from pywgsmoke.sim.simulation import MAX_SPEED


def one_line(r, code=2):
    assert r.returncode == code, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


def main_line(capsys, *args):
    """cli.main in this process (for checks made before the GPU): its one stderr line."""
    assert cli.main(list(args)) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and captured.out == "", captured
    return lines[0]


# --------------------------------------------------------------------------------------------
# 7: every field's type


def wrong_values(hint):
    """Values of the wrong type for an annotation (each must be refused)."""
    if hint is bool:
        return ["false", 1, 0.0, None]
    if hint is int:
        return [2.0, True, "3", None]
    if hint is float:
        return ["1.0", True, 1j, None]
    if hint is str:
        return [1, True, None]
    if hint == Vec3:
        return ["abc", (1.0, "a", 2.0), (True, 0.0, 0.0), 3.0]
    if hint == Spheres:
        return ["x", ((0.0, 0.5, 0.0),), (((0.0, 0.5, 0.0), "0.1"),)]
    if hint == Emitters:
        return ["x", (3,), ({"shape": "disc"},)]
    if hint == Bursts:
        return ["x", ((1.0,),), ((1.0, 2.5),), (("1", 3),)]
    if hint == Path:
        return ["x", ((0.0, 1.0, 2.0),), ((0.0, "a", 0.0, 0.0),)]
    if hint == tuple[Path, ...]:
        return ["x", ("x",), (((0.0, 1.0, 2.0),),)]
    args = typing.get_args(hint)
    if type(None) in args:  # X | None: None is fine, the rest of X's wrong values are not
        return [v for v in wrong_values(next(a for a in args if a is not type(None)))
                if v is not None]
    raise AssertionError(f"no wrong values for {hint!r}: add them with the new field's type")


FIELDS = [(f.name, v) for f in dataclasses.fields(SimParams)
          for v in wrong_values(typing.get_type_hints(SimParams)[f.name])]
EMITTER_FIELDS = [(f.name, v) for f in dataclasses.fields(Emitter)
                  for v in wrong_values(typing.get_type_hints(Emitter)[f.name])]


@pytest.mark.parametrize("name,value", FIELDS, ids=[f"{n}={v!r}" for n, v in FIELDS])
def test_every_simparams_field_refuses_a_wrong_type(name, value):
    with pytest.raises(ParameterError, match=f"^{name}"):
        SimParams(**{name: value})


@pytest.mark.parametrize("name,value", EMITTER_FIELDS,
                         ids=[f"{n}={v!r}" for n, v in EMITTER_FIELDS])
def test_every_emitter_field_refuses_a_wrong_type(name, value):
    with pytest.raises(ParameterError, match=f"^{name}"):
        Emitter(**{name: value})


def test_numbers_are_normalised_and_numpy_scalars_taken():
    p = SimParams(stiffness=4, max_particles=np.int64(1000), clamp_pressure=np.bool_(False),
                  buoyancy=np.float32(2.5), wind=[1, 0, 0])
    assert type(p.stiffness) is float and type(p.max_particles) is int
    assert p.clamp_pressure is False and p.buoyancy == 2.5 and p.wind == (1.0, 0.0, 0.0)
    assert SimParams(stiffness=4) == SimParams(stiffness=4.0)


@pytest.mark.parametrize("field,value", [("slices", 32.0), ("slices", True), ("exposure", "1"),
                                         ("sprite_size", 1j), ("color_attenuation", "abc"),
                                         ("color_attenuation", (0.5, True, 1.0))])
def test_render_params_types(field, value):
    with pytest.raises(ParameterError, match=f"^{field}[=[]"):
        RenderParams(**{field: value})


@pytest.mark.parametrize("text,match", [
    ('[simulation]\nclamp_pressure = "false"',
     "simulation.clamp_pressure='false': must be a boolean"),
    ("[simulation]\nclamp_pressure = 1", "simulation.clamp_pressure=1: must be a boolean"),
    ("[simulation]\nmax_particles = 2e4", "simulation.max_particles=20000.0: must be an int"),
    ("[simulation]\ngrid_sort = 1", "simulation.grid_sort=1: must be a string"),
    ('[emitter]\nrate = "300"', "emitter.rate='300': must be a number"),
    ('[camera]\nyaw = "30"', "camera.yaw='30': must be a number"),
    ('[light]\ndirection = [1, "a", 2]', r"light.direction\[1\]='a': must be a number"),
    ("[materials]\nsmoke = true", "materials.smoke=True: must be three numbers"),
    ("[render]\nslices = 32.0", "render.slices=32.0: must be an integer"),
    ("[render]\nexposure = false", "render.exposure=False: must be a number"),
])
def test_scene_file_types_name_the_key(text, match):
    with pytest.raises(SceneError, match=f"^s.toml: {match}"):
        scenefile.parse(tomllib.loads(text), "s.toml")


@pytest.mark.slow
def test_a_string_boolean_stops_check_and_render_before_the_gpu(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('[simulation]\nclamp_pressure = "false"\n')
    for args in (("scene", "--check", str(scene)),
                 ("render", "--scene", str(scene), "--output", str(tmp_path / "x.png"))):
        line = one_line(run_cli(*args))
        assert f"{scene}: simulation.clamp_pressure='false'" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


# --------------------------------------------------------------------------------------------
# 10: seed range, a sphere covering the domain, plurals


def test_seed_is_range_checked(tmp_path, capsys):
    assert SimParams(seed=MAX_SEED).seed == MAX_SEED
    with pytest.raises(ParameterError, match="seed=4294967296"):
        SimParams(seed=MAX_SEED + 1)
    line = main_line(capsys, "render", "--seed", "4294967296", "--output",
                     str(tmp_path / "x.png"))
    assert "--seed=4294967296: allowed range [0, 4294967295]" in line


def test_a_sphere_covering_the_whole_domain_is_refused():
    box = dict(domain_min=(-0.6, 0.0, -0.6), domain_max=(0.6, 1.5, 0.6),
               emitter_position=(0.55, 0.05, 0.55))
    with pytest.raises(ParameterError, match=r"spheres\[0\].*covers the whole domain"):
        SimParams(spheres=(((0.0, 0.75, 0.0), 1.2),), **box)
    # One that leaves the corners free is an obstacle like any other.
    SimParams(spheres=(((0.0, 0.75, 0.0), 1.0),), **box)


@pytest.mark.slow
def test_scene_check_speaks_in_singulars(tmp_path):
    scene = tmp_path / "one.toml"
    scene.write_text("[simulation]\nmax_particles = 1\n[render]\nslices = 1\n"
                     "[[spheres]]\ncenter = [0, 0.7, 0]\nradius = 0.1\n")
    r = run_cli("scene", "--check", str(scene))
    assert r.returncode == 0, r.stderr
    assert "(1 particle, 1 sphere, 1 slice)" in r.stdout


def test_plural():
    assert [cli.plural(n, "frame") for n in (0, 1, 2)] == ["0 frames", "1 frame", "2 frames"]
    assert cli.describe_files(["a_0.png", "a_1.png", "a_2.png"]) == \
        "3 files, a_0.png .. a_2.png"


# --------------------------------------------------------------------------------------------
# 6: the frame rate and the steps it implies


@pytest.mark.parametrize("command", ["render", "export"])
@pytest.mark.parametrize("fps,match", [("1e-300", "--fps=1e-300: allowed range"),
                                       ("0", "--fps=0.0: allowed range"),
                                       ("inf", "--fps=inf"), ("5000", "--fps=5000.0")])
def test_fps_is_bounded(tmp_path, capsys, command, fps, match):
    out = tmp_path / ("x.png" if command == "render" else "frames")
    assert match in main_line(capsys, command, "--fps", fps, "--output", str(out),
                              "--frames", "2")
    assert not out.exists()


def test_steps_per_frame_are_bounded(tmp_path, capsys):
    scene = tmp_path / "fine.toml"
    scene.write_text("[simulation]\ndt = 1e-6\n")
    line = main_line(capsys, "export", "--scene", str(scene), "--frames", "1",
                     "--output", str(tmp_path / "o"))
    assert "--fps=30.0: a frame would take 33334 steps of dt = 1e-06 s" in line
    assert cli.frame_rate("--fps", 0.1, 0.005) == 0.1  # 2000 steps: allowed


# --------------------------------------------------------------------------------------------
# 10: info --memory


@pytest.mark.parametrize("n,match", [("0", "--memory=0: allowed range 1..67108864"),
                                     ("-5", "--memory=-5"),
                                     (str(10**12), "--memory=1000000000000: allowed range")])
def test_info_memory_range(capsys, n, match):
    line = main_line(capsys, "info", "--memory", n)
    assert match in line and "max_particles" not in line


@pytest.mark.slow
def test_info_memory_beyond_the_adapter(device):
    from pywgsmoke.sim.layout import PARTICLE_DTYPE

    too_many = device.limits["max-storage-buffer-binding-size"] // PARTICLE_DTYPE.itemsize + 1
    line = one_line(run_cli("info", "--memory", str(too_many)))
    assert f"--memory={too_many}: this adapter holds at most {too_many - 1}" in line


# --------------------------------------------------------------------------------------------
# 8, 9: set_particles


@pytest.fixture(scope="module")
def sim(device):
    # A closed box: particles at the speed limit hit the lid instead of leaving.
    return Simulation(SimParams(max_particles=64, emit_rate=0.0, walls="box"), device=device)


Z3, ONE = np.zeros((1, 3)), np.ones(1)


@pytest.mark.parametrize("args,match", [
    ((np.full((1, 3), 1e39), Z3, ONE), "position: 1e[+]39 is outside the float32 range"),
    ((Z3, Z3, np.array([1e39])), "lifetime: 1e[+]39 is outside the float32 range"),
    ((Z3 + 1j, Z3, ONE), "position: holds complex numbers"),
    ((Z3, Z3, ONE + 0j), "lifetime: holds complex numbers"),
    (([[0, 1j, 0]], Z3, ONE), "position: holds complex numbers"),
    ((Z3, np.array([[1e38, 0.0, 0.0]]), ONE), r"velocity\[0\]: speed 1e[+]38 m/s, at most"),
    ((Z3, np.array([[0.0, 1.001 * MAX_SPEED, 0.0]]), ONE), r"velocity\[0\]: speed 3.001e[+]08"),
    ((np.zeros((1, 3), bool), Z3, ONE), "position: holds booleans"),
    (([["0", "0", "0"]], Z3, ONE), "position: holds strings"),
])
def test_set_particles_refuses(sim, args, match):
    with pytest.raises(ParameterError, match=match):
        sim.set_particles(*args)


def test_set_particles_at_the_speed_limit_stays_finite(sim):
    rng = np.random.default_rng(1)
    vel = rng.normal(size=(10, 3))
    vel *= 0.999 * MAX_SPEED / np.linalg.norm(vel, axis=1)[:, None]
    sim.set_particles(rng.uniform(0.2, 0.21, (10, 3)), vel, np.ones(10))
    sim.step(0.1)
    state = sim.read_particles()
    assert len(state) == 10
    assert np.isfinite(state.position).all() and np.isfinite(state.velocity).all()


def test_a_particle_on_domain_max_is_kept_like_one_on_domain_min(sim):
    p = sim.params
    lo, hi = np.array(p.domain_min), np.array(p.domain_max)
    mid = (lo + hi) / 2
    pos = np.array([lo, hi, [mid[0], hi[1], mid[2]], [hi[0], mid[1], lo[2]]])
    sim.set_particles(pos, np.zeros((4, 3)), np.ones(4))
    sim.step()
    state = sim.read_particles()
    assert len(state) == 4
    assert (state.position < hi.astype(np.float32)).all()
    np.testing.assert_allclose(state.position[1], hi, atol=1e-4)  # moved inside, not away


def test_a_large_box_moves_the_particle_one_float_inside():
    from pywgsmoke.sim.simulation import _inside_upper_faces

    top = (1e4, 1e4, 1e4)
    moved = _inside_upper_faces(np.array([top], np.float32), top)
    assert (moved < np.float32(1e4)).all() and (moved > np.float32(9999.99)).all()


# --------------------------------------------------------------------------------------------
# The command line catches user errors only


def test_parameter_errors_are_value_errors_and_scene_errors_parameter_errors():
    assert issubclass(ParameterError, ValueError) and issubclass(SceneError, ParameterError)
    assert issubclass(cli.UserError, ParameterError)


def test_a_bug_keeps_its_traceback_and_exits_1():
    code = ("import sys; from pywgsmoke import cli, scenefile\n"
            "def dump(*a): raise ValueError('a bug, not bad input')\n"
            "scenefile.dump = dump\n"
            "sys.exit(cli.main(['scene', '--dump']))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 1
    assert "Traceback" in r.stderr and "ValueError: a bug, not bad input" in r.stderr
    assert "pywgsmoke: error" not in r.stderr


def test_a_parameter_error_is_one_line_exit_2(monkeypatch, capsys):
    def bad(*a):
        raise ParameterError("--thing=3: allowed range 0..2")

    monkeypatch.setattr(scenefile, "dump", bad)
    assert cli.main(["scene", "--dump"]) == 2
    assert capsys.readouterr().err == "pywgsmoke: error: --thing=3: allowed range 0..2\n"


def test_a_bench_bug_is_not_taken_for_bad_input(monkeypatch):
    import pywgsmoke.bench.sim as bench_sim

    def broken(args):
        raise ValueError("could not broadcast")

    monkeypatch.setattr(bench_sim, "main", broken)
    with pytest.raises(ValueError, match="could not broadcast"):
        cli.main(["bench", "sim"])


def test_finite_checks_still_name_the_value():
    with pytest.raises(ParameterError, match="buoyancy=nan"):
        SimParams(buoyancy=math.nan)
