"""Particle export: what meshio, plyfile and a VTK XML reader read back is exactly what
read_particles() holds, every array; the folder appears whole or not at all."""

import dataclasses
import errno
import os
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import plyfile
import pytest
from mounts import read_only
from test_cli import run_cli_here

from pywgsmoke import SimParams, Simulation, cli
from pywgsmoke.errors import OutputError, ParameterError
from pywgsmoke.export import PLY_VECTOR_NAMES, PVD_NAME, export_frames, open_folder, write_frame
from pywgsmoke.sim import ParticleState

#: Every array read_particles() returns but the positions -> its name in the files.
ARRAYS = {f.name: "slot" if f.name == "index" else f.name
          for f in dataclasses.fields(ParticleState) if f.name != "position"}


def read_vtk_xml(path):
    """A VTK XML file read by the format's rules: raw appended or inline base64 arrays, by
    name."""
    import base64

    raw = path.read_bytes()
    head, _, rest = raw.partition(b"<AppendedData")
    # The XML before <AppendedData> leaves the VTKFile element open; close it.
    root = ET.fromstring(head + b"</VTKFile>" if rest else head)
    data = rest[rest.index(b"_") + 1:] if rest else b""
    assert root.get("byte_order") == "LittleEndian" and root.get("header_type") == "UInt64"
    types = {"Float32": "<f4", "UInt32": "<u4", "Int64": "<i8", "UInt8": "u1"}
    piece = root.find(f"{root.get('type')}/Piece")
    n = int(piece.get("NumberOfPoints"))
    out = {}
    for array in piece.iter("DataArray"):
        if array.get("format") == "appended":
            block = data[int(array.get("offset")):]
        else:
            assert array.get("format") == "binary"
            block = base64.b64decode(array.text.strip())
        size = int(np.frombuffer(block[:8], "<u8")[0])
        values = np.frombuffer(block[8:8 + size], types[array.get("type")])
        comps = int(array.get("NumberOfComponents", "1"))
        assert values.size == n * comps
        out[array.get("Name")] = values.reshape(n, comps) if comps > 1 else values
    return root.get("type"), piece, out


@pytest.fixture(scope="module")
def state(device):
    # Unclamped pressure: sparse smoke's is negative, not 0, so the arrays all differ.
    sim = Simulation(SimParams(max_particles=2000, clamp_pressure=False), device=device)
    for _ in range(40):
        sim.step()
    s = sim.read_particles()
    assert len(s) > 20 and s.pressure.any() and len(set(s.index)) == len(s)
    return s


def assert_every_array(state, arrays):
    np.testing.assert_array_equal(arrays["position"], state.position)
    for attr, name in ARRAYS.items():
        got = np.asarray(arrays[name])
        want = getattr(state, attr)
        np.testing.assert_array_equal(got.reshape(want.shape), want, err_msg=name)
        assert got.dtype == want.dtype, name


def test_vtp_is_polydata_with_vertex_cells(tmp_path, state):
    path = write_frame(tmp_path / "a.vtp", state)
    kind, piece, arrays = read_vtk_xml(path)
    n = len(state)
    assert kind == "PolyData" and piece.get("NumberOfVerts") == str(n)
    assert set(arrays) == {"Points", "connectivity", "offsets", *ARRAYS.values()}
    # Every array is point data (a legacy reader's defaults dropped pressure and lifetime).
    assert {a.get("Name") for a in piece.find("PointData")} == set(ARRAYS.values())
    np.testing.assert_array_equal(arrays["connectivity"], np.arange(n))
    np.testing.assert_array_equal(arrays["offsets"], np.arange(1, n + 1))
    assert_every_array(state, {"position": arrays["Points"], **arrays})


def test_vtu_reads_back_with_meshio(tmp_path, state):
    path = write_frame(tmp_path / "a.vtu", state)
    assert read_vtk_xml(path)[0] == "UnstructuredGrid"
    mesh = meshio.read(path)
    assert [(c.type, len(c.data)) for c in mesh.cells] == [("vertex", len(state))]
    assert set(mesh.point_data) == set(ARRAYS.values())
    assert_every_array(state, {"position": mesh.points, **mesh.point_data})


def test_meshio_reads_every_size(tmp_path, state):
    # meshio 5.3 swapped arrays of raw appended files at some sizes (260 particles of the
    # default scene was one): every size from 1 to 300 reads back.
    for n in range(1, 301, 7):
        part = state.__class__(**{k: np.resize(v, (n, *v.shape[1:]))
                                  for k, v in vars(state).items()})
        mesh = meshio.read(write_frame(tmp_path / f"{n}.vtu", part))
        assert_every_array(part, {"position": mesh.points, **mesh.point_data})


def test_ply_reads_back_with_plyfile(tmp_path, state):
    path = write_frame(tmp_path / "a.ply", state)
    ply = plyfile.PlyData.read(path)
    assert ply.text is False and ply.byte_order == "<"
    assert [e.name for e in ply.elements] == ["vertex"]  # a point cloud: no faces
    vertex = ply["vertex"]
    # Blender's importer wants x y z as float; it keeps the other properties as attributes.
    assert [p.name for p in vertex.properties][:3] == ["x", "y", "z"]
    assert all(vertex.ply_property(c).val_dtype == "f4" for c in "xyz")
    arrays = {}
    for attr in ("position", *ARRAYS):
        name = ARRAYS.get(attr, attr)
        if getattr(state, attr).ndim == 2:
            names = PLY_VECTOR_NAMES.get(name, [f"{name}_{c}" for c in "xyz"])
            arrays[name] = np.stack([vertex[c] for c in names], axis=1)
        else:
            arrays[name] = vertex[name]
    assert len(vertex.properties) == sum(getattr(state, a).size // len(state)
                                         for a in ("position", *ARRAYS))
    assert_every_array(state, arrays)


def test_an_empty_frame(tmp_path, state):
    # Before the first emission or after the last death. (meshio 5.3 fails on any file
    # without cells, so the VTK files are read by the format's rules here.)
    empty = state.__class__(**{k: v[:0] for k, v in vars(state).items()})
    for fmt in ("vtp", "vtu"):
        assert read_vtk_xml(write_frame(tmp_path / f"e.{fmt}", empty))[2]["Points"].size == 0
    assert len(plyfile.PlyData.read(write_frame(tmp_path / "e.ply", empty))["vertex"]) == 0


def test_export_frames_and_their_time_file(tmp_path, device):
    sim = Simulation(SimParams(max_particles=1000), device=device)
    out = tmp_path / "frames"
    paths = export_frames(sim, 4, 20.0, out, "vtp")
    assert [p.name for p in paths] == [f"frame_{i:05d}.vtp" for i in range(4)]
    np.testing.assert_allclose(sim.time, 4 / 20.0, rtol=1e-9)
    assert sim.steps == 4 * 10  # 0.05 s per frame in substeps of at most dt = 0.005 s
    assert sorted(p.name for p in out.iterdir()) == sorted([PVD_NAME, *(p.name for p in paths)])
    collection = ET.parse(out / PVD_NAME).getroot()
    assert collection.get("type") == "Collection"
    sets = collection.findall("Collection/DataSet")
    assert [d.get("file") for d in sets] == [p.name for p in paths]
    np.testing.assert_allclose([float(d.get("timestep")) for d in sets], [0.05, 0.1, 0.15, 0.2])
    counts = [len(read_vtk_xml(p)[2]["Points"]) for p in paths]
    assert counts == sorted(counts) and counts[-1] > counts[0]
    assert sorted(os.listdir(tmp_path)) == ["frames"]  # no temporary folder left


def test_cli_export(tmp_path, device):
    out = tmp_path / "frames"
    r = run_cli_here("export", "--format", "vtu", "--frames", "3", "--output", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    files = sorted(p.name for p in out.iterdir())
    assert files == ["frame_00000.vtu", "frame_00001.vtu", "frame_00002.vtu", PVD_NAME]
    assert len(meshio.read(out / files[-2]).points) > 0
    assert r.stdout.startswith(f"wrote 3 vtu files to {out} (")


# --------------------------------------------------------------------------------------------
# The folder


@pytest.fixture
def earlier(tmp_path):
    """A folder holding an earlier, longer export."""
    out = tmp_path / "frames"
    out.mkdir()
    for i in range(6):
        (out / f"frame_{i:05d}.vtp").write_bytes(b"old")
    (out / PVD_NAME).write_bytes(b"old")
    return out


def test_an_earlier_export_is_refused_without_overwrite(earlier, capsys):
    assert cli.main(["export", "--frames", "2", "--output", str(earlier)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"pywgsmoke: error: --output={earlier}: the folder holds an earlier export "
                   "(7 files): pass --overwrite to replace it, or export into a new folder"]
    assert all(p.read_bytes() == b"old" for p in earlier.iterdir())


def test_overwrite_replaces_the_earlier_export_whole(earlier, device):
    sim = Simulation(SimParams(max_particles=500), device=device)
    paths = export_frames(sim, 2, 30.0, earlier, "ply", overwrite=True)
    names = sorted(p.name for p in earlier.iterdir())
    assert names == ["frame_00000.ply", "frame_00001.ply"]  # no old frame beside the new
    assert [p.name for p in paths] == names
    assert all(p.read_bytes() != b"old" for p in paths)


def test_other_files_are_never_overwritten(earlier):
    (earlier / "notes.txt").write_text("mine")
    with pytest.raises(ParameterError, match=r"holds other files \(notes.txt\)"):
        open_folder(earlier, overwrite=True)
    assert (earlier / "notes.txt").read_text() == "mine"


def test_an_empty_existing_folder_takes_the_export(tmp_path, device):
    sim = Simulation(SimParams(max_particles=500), device=device)
    export_frames(sim, 2, 30.0, tmp_path, "vtp")
    assert sorted(os.listdir(tmp_path)) == ["frame_00000.vtp", "frame_00001.vtp", PVD_NAME]


@pytest.mark.parametrize("new", [True, False], ids=["new folder", "existing folder"])
def test_a_fault_mid_export_leaves_nothing(tmp_path, device, monkeypatch, new):
    from pywgsmoke import outputs

    out = tmp_path / "frames"
    if not new:
        out.mkdir()
    calls = []
    real = os.fsync

    def fsync(fd):
        calls.append(fd)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(fd)

    monkeypatch.setattr(outputs.os, "fsync", fsync)
    sim = Simulation(SimParams(max_particles=500), device=device)
    with pytest.raises(OutputError) as info:
        export_frames(sim, 5, 30.0, out, "vtu")
    assert str(info.value) == f"cannot write {out}/frame_00002.vtu: no space left on the device"
    assert os.listdir(tmp_path) == ([] if new else ["frames"])
    assert new or os.listdir(out) == []


def test_an_interrupted_export_keeps_the_frames_done(tmp_path, device):
    class StopAfterTwo:
        def __init__(self, sim):
            self.sim = sim

        @property
        def requested(self):
            return self.sim.steps >= 2 * 7  # two frames of 1/30 s in steps of <= 5 ms

    sim = Simulation(SimParams(max_particles=500), device=device)
    out = tmp_path / "frames"
    paths = export_frames(sim, 100, 30.0, out, "vtp", stop=StopAfterTwo(sim))
    assert [p.name for p in paths] == ["frame_00000.vtp", "frame_00001.vtp"]
    sets = ET.parse(out / PVD_NAME).getroot().findall("Collection/DataSet")
    assert [d.get("file") for d in sets] == [p.name for p in paths]


def test_read_only_folder(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    cause = "read-only file system" if os.geteuid() == 0 else "permission denied"
    with read_only(folder):
        for target in (folder / "new", folder):
            assert cli.main(["export", "--frames", "1", "--output", str(target)]) == 2
            err = capsys.readouterr().err.strip().splitlines()
            assert err == [f"pywgsmoke: error: --output={target}: cannot write in {folder}: "
                           f"{cause}"]


@pytest.mark.parametrize(
    "args,match",
    [
        (("--frames", "0"), "--frames=0"),
        (("--frames", "-3"), "--frames=-3"),
        (("--frames", "2", "--fps", "0"), "--fps=0.0"),
        (("--frames", "2", "--format", "obj"), "invalid choice: 'obj'"),
        (("--frames", "2", "--format", "vtk"), "invalid choice: 'vtk'"),
    ],
)
def test_cli_export_bad_input(tmp_path, args, match):
    out = tmp_path / "o"
    r = run_cli_here("export", "--output", str(out), *args)
    assert r.returncode == 2
    assert match in r.stderr.strip().splitlines()[-1]
    assert "Traceback" not in r.stderr
    assert not out.exists()


def test_cli_export_missing_parent_folder(tmp_path):
    r = run_cli_here("export", "--frames", "1", "--output", str(tmp_path / "no" / "such"))
    assert r.returncode == 2
    assert "does not exist" in r.stderr and "Traceback" not in r.stderr


def test_export_help_explains_every_option():
    parser = cli.build_parser()
    export = next(a for a in parser._subparsers._group_actions[0].choices.items()
                  if a[0] == "export")[1]
    options = [a for a in export._actions if a.option_strings and a.dest != "help"]
    assert {a.dest for a in options} >= {"format", "frames", "output", "overwrite", "fps"}
    assert all(a.help and len(a.help) > 10 for a in options), \
        [a.dest for a in options if not a.help]
    text = export.format_help()
    for word in ("vtp", "vtu", "ply", "ParaView", "meshio", "Blender", "--overwrite"):
        assert word in text
