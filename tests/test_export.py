"""Particle export: the files parse back to exactly the particles the simulation holds."""

import numpy as np
import pytest
from test_cli import run_cli

from pywgsmoke import SimParams, Simulation
from pywgsmoke.export import PLY_PROPERTIES, export_frames, write_ply, write_vtk


def read_ply(path):
    raw = path.read_bytes()
    head, body = raw.split(b"end_header\n", 1)
    lines = head.decode().splitlines()
    assert lines[0] == "ply" and lines[1] == "format binary_little_endian 1.0"
    n = int(next(ln for ln in lines if ln.startswith("element vertex")).split()[-1])
    props = [ln.split()[-1] for ln in lines if ln.startswith("property float")]
    assert tuple(props) == PLY_PROPERTIES
    data = np.frombuffer(body, "<f4")
    assert data.size == n * len(props)  # nothing after the data
    return data.reshape(n, len(props))


def read_vtk(path):
    raw = path.read_bytes()
    out = {}

    def take(marker, count, dtype):
        nonlocal raw
        start = raw.index(marker)
        start = raw.index(b"\n", start + len(marker)) + 1
        size = count * np.dtype(dtype).itemsize
        chunk = np.frombuffer(raw[start:start + size], dtype)
        raw = raw[start + size:]
        return chunk

    head = raw[:200].decode(errors="replace")
    assert head.startswith("# vtk DataFile Version 3.0") and "BINARY" in head
    n = int(raw.split(b"POINTS ")[1].split()[0])
    out["position"] = take(b"POINTS", 3 * n, ">f4").reshape(n, 3)
    cells = take(b"VERTICES", 2 * n, ">i4").reshape(n, 2)
    np.testing.assert_array_equal(cells[:, 1], np.arange(n))
    out["velocity"] = take(b"VECTORS velocity", 3 * n, ">f4").reshape(n, 3)
    for name in ("density", "pressure", "lifetime"):
        out[name] = take(f"SCALARS {name}".encode() + b" float 1\nLOOKUP_TABLE", n, ">f4")
    return out


@pytest.fixture(scope="module")
def state(device):
    sim = Simulation(SimParams(max_particles=2000), device=device)
    for _ in range(40):
        sim.step()
    s = sim.read_particles()
    assert len(s) > 20
    return s


def test_ply_round_trip(tmp_path, state):
    path = tmp_path / "a.ply"
    write_ply(path, state)
    data = read_ply(path)
    np.testing.assert_array_equal(data[:, 0:3], state.position)
    np.testing.assert_array_equal(data[:, 3:6], state.velocity)
    np.testing.assert_array_equal(data[:, 6], state.density)
    assert not list(tmp_path.glob(".*.part"))


def test_vtk_round_trip(tmp_path, state):
    path = tmp_path / "a.vtk"
    write_vtk(path, state)
    data = read_vtk(path)
    for name in ("position", "velocity", "density", "pressure", "lifetime"):
        np.testing.assert_array_equal(data[name], getattr(state, name), err_msg=name)


def test_export_frames_advances_by_one_over_fps(tmp_path, device):
    sim = Simulation(SimParams(max_particles=1000), device=device)
    paths = export_frames(sim, 4, 20.0, tmp_path, "ply")
    assert [p.name for p in paths] == [f"frame_{i:05d}.ply" for i in range(4)]
    np.testing.assert_allclose(sim.time, 4 / 20.0, rtol=1e-9)
    assert sim.steps == 4 * 10  # 0.05 s per frame in substeps of at most dt = 0.005 s
    counts = [len(read_ply(p)) for p in paths]
    assert counts == sorted(counts) and counts[-1] > counts[0]


def test_cli_export(tmp_path, device):
    out = tmp_path / "frames"
    r = run_cli("export", "--format", "vtk", "--frames", "3", "--output", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    files = sorted(out.iterdir())
    assert [f.name for f in files] == ["frame_00000.vtk", "frame_00001.vtk", "frame_00002.vtk"]
    assert len(read_vtk(files[-1])["position"]) > 0


@pytest.mark.parametrize(
    "args,match",
    [
        (("--frames", "0"), "--frames=0"),
        (("--frames", "-3"), "--frames=-3"),
        (("--frames", "2", "--fps", "0"), "--fps=0.0"),
        (("--frames", "2", "--format", "obj"), "invalid choice: 'obj'"),
    ],
)
def test_cli_export_bad_input(tmp_path, args, match):
    out = tmp_path / "o"
    r = run_cli("export", "--output", str(out), *args)
    assert r.returncode == 2
    assert match in r.stderr.strip().splitlines()[-1]
    assert "Traceback" not in r.stderr
    assert not out.exists() or not any(out.iterdir())


def test_cli_export_missing_parent_folder(tmp_path):
    r = run_cli("export", "--frames", "1", "--output", str(tmp_path / "no" / "such"))
    assert r.returncode == 2
    assert "does not exist" in r.stderr and "Traceback" not in r.stderr
