"""The command line, through a subprocess as a user runs it (and in-process where the test
needs to fake the machine)."""

import json
import os
import subprocess
import sys

import pytest

from pywgsmoke import cli, gpu


def run_cli(*args, timeout=300):
    """`pywgsmoke ARGS` in a new interpreter: for what depends on the process itself (its
    exit status at a signal or a closed pipe, its environment, a device of its own)."""
    env = dict(os.environ)
    return subprocess.run(
        [sys.executable, "-m", "pywgsmoke", *args],
        capture_output=True, text=True, timeout=timeout, env=env,
    )


def run_cli_here(*args):
    """`pywgsmoke ARGS` through ``cli.main`` in this process, what it prints captured: the
    same command without a new interpreter, device and pipelines (seconds each on a CPU
    adapter). Not for --adapter, which sets the environment for the rest of the process."""
    import contextlib
    import io

    assert "--adapter" not in args
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main([str(a) for a in args])
        except SystemExit as exc:  # argparse's usage errors and --help
            code = exc.code if isinstance(exc.code, int) else 2
    return subprocess.CompletedProcess(["pywgsmoke", *args], code, out.getvalue(),
                                       err.getvalue())


@pytest.mark.slow
def test_info_lists_the_chosen_adapter(device):
    r = run_cli("info")
    assert r.returncode == 0, r.stderr
    assert "chosen:" in r.stdout
    assert "max-storage-buffers-per-shader-stage" in r.stdout
    assert "timestamp-query" in r.stdout


@pytest.mark.slow
def test_a_reader_that_stops_early_gets_no_traceback(device):
    # `pywgsmoke info | head -0`: the reader is gone before info prints.
    proc = subprocess.Popen([sys.executable, "-m", "pywgsmoke", "info"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=300)
    assert "Traceback" not in err and "BrokenPipeError" not in err, err
    assert proc.returncode == 141


@pytest.mark.slow
def test_info_memory_reports_bytes_per_particle_and_cell(device):
    from pywgsmoke.sim.memory import simulation_bytes

    report = simulation_bytes(4000, device)
    # Every buffer counted once, and the split into per-particle and per-cell figures adds up.
    assert report["total"] == sum(report["buffers"].values())
    assert 150 < report["per_particle"] < 256
    assert 0 < report["per_cell"] <= 16
    # A million particles in the default box fit in 256 MB of GPU memory.
    assert report["per_particle"] * 1_000_000 + report["per_cell"] * report["cells"] < 256e6
    r = run_cli("info", "--memory", "4000")
    assert r.returncode == 0, r.stderr
    assert f"bytes per particle: {report['per_particle']:.1f}" in r.stdout
    assert "per grid cell" in r.stdout


@pytest.mark.slow
def test_unknown_adapter_is_one_line_exit_2(device):
    r = run_cli("--adapter", "no-such-gpu", "info")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "no-such-gpu" in lines[0], r.stderr
    assert "Traceback" not in r.stderr


def test_no_adapter_at_all(monkeypatch, capsys):
    monkeypatch.setattr(gpu, "enumerate_adapters", lambda: [])
    assert cli.main(["info"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "no WebGPU adapter" in err[0] and "mesa-vulkan-drivers" in err[0]


@pytest.mark.slow
def test_bench_sim_json_is_exactly_one_object(device):
    r = run_cli("bench", "sim", "--particles", "3000", "--steps", "3", "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)  # nothing else on stdout
    assert set(result) >= {"particles", "ms_per_step", "stages", "neighbours", "adapter"}
    assert result["particles"] == 3000
    assert result["ms_per_step"] > 0
    assert 8 < result["neighbours"] < 16  # ~11 at the report's number density
    assert "simulate_particle" in result["stages"] or "total" in result["stages"]
    # Every pass is reported under one of the report's stages (sim.STAGES).
    from pywgsmoke.sim import STAGES

    if "total" not in result["stages"]:
        assert set(result["stages"]) <= set(STAGES), set(result["stages"]) - set(STAGES)


@pytest.mark.parametrize(
    "args,match",
    [
        (("bench", "sim", "--particles", "0", "--steps", "1"), "--particles=0"),
        (("bench", "sim", "--particles", "100", "--steps", "0"), "--steps=0"),
        (("bench", "sim", "--particles", "100", "--dt", "nan"), "--dt=nan"),
    ],
)
def test_bench_bad_input_one_line_exit_2(device, args, match):
    r = run_cli(*args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], r.stderr


@pytest.mark.parametrize(
    "args,match",
    [
        (("--time-scale", "0"), "--time-scale=0.0"),
        (("--time-scale", "2"), "--time-scale=2.0"),
        (("--dt", "0.5"), "--dt=0.5"),
        (("--plot", "/no/such/folder/growth.png"), "folder does not exist"),
        (("--plot", "growth.txt"), "--plot=growth.txt: use a .png"),
        (("--until", "5"), "--until=5.0"),
        (("--render-size", "0x5"), "--render-size=0x5"),
        (("--render-size", "big"), "--render-size=big"),
    ],
)
@pytest.mark.slow
def test_bench_growth_bad_input(args, match):
    r = run_cli("bench", "growth", *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], r.stderr


def test_version():
    from pywgsmoke import __version__

    r = run_cli("--version", timeout=300)
    assert r.returncode == 0, r.stderr
    line = r.stdout.strip()
    assert line.startswith(f"pywgsmoke {__version__} (wgpu ") and "Python " in line


def test_top_level_help_names_every_command_and_bench():
    r = run_cli("--help", timeout=300)
    assert r.returncode == 0
    for word in ("run", "render", "export", "scene", "info", "bench", "demo", "--version"):
        assert word in r.stdout
    text = " ".join(r.stdout.split())  # argparse wraps long help lines
    assert ", ".join(cli.BENCHES) in text and "growth" in cli.BENCHES


@pytest.mark.slow
def test_run_options_reach_the_window(monkeypatch, device):
    pytest.importorskip("imgui_bundle")
    from rendercanvas.offscreen import RenderCanvas

    from pywgsmoke import app

    opened, viewers = [], []

    class Loop:
        def call_soon(self, callback):  # app.run_loop installs its signal handlers this way
            callback()

        def stop(self):
            pass

        def run(self):
            for _ in range(2):
                viewers[-1].canvas.draw()

    def open_window(config, backend="auto", size=app.WINDOW_SIZE, **kw):
        opened.append((backend, size))
        return RenderCanvas(size=size), Loop()

    class Recorded(app.SmokeApp):
        def __init__(self, canvas, config, **kw):
            kw["device"] = device
            super().__init__(canvas, config, **kw)
            viewers.append(self)

    monkeypatch.setattr(app, "open_window", open_window)
    monkeypatch.setattr(app, "SmokeApp", Recorded)
    assert cli.main(["run", "--size", "320x200", "--no-gui", "--backend", "pyside6"]) == 0
    assert opened[-1] == ("pyside6", (320, 200))
    assert viewers[-1].gui is None and viewers[-1].frames == 2
    assert cli.main(["run", "--size", "320x200"]) == 0
    assert opened[-1] == ("auto", (320, 200))
    assert viewers[-1].gui is not None  # the panel, imgui-bundle being installed


@pytest.mark.parametrize("size", ["0x200", "320", "320x9000"])
def test_run_bad_size_one_line_exit_2(size, capsys):
    assert cli.main(["run", "--size", size]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"--size={size}" in err[0]


def test_run_accepts_every_qt_binding_name():
    parser = cli.build_parser()
    for name in ("glfw", "qt", "pyside6", "pyqt6", "pyside2", "pyqt5"):
        assert parser.parse_args(["run", "--backend", name]).backend == name


def test_help_loads_no_gpu_code_and_lists_every_bench():
    # The argument parser imports the bench modules for their options; none may load wgpu
    # (a slow import, and a broken GPU stack must not hide a subcommand).
    code = ("import sys\n"
            "from pywgsmoke import cli\n"
            "parser = cli.build_parser()\n"
            "bench = [a for a in parser._subparsers._group_actions[0].choices['bench']._actions\n"
            "         if a.dest == 'bench'][0]\n"
            "print(sorted(bench.choices))\n"
            "print('wgpu' in sys.modules)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    names, loaded = r.stdout.splitlines()
    assert names == str(sorted(cli.BENCHES)), names
    assert loaded == "False"
