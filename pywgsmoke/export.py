"""Particle export for ParaView, meshio and Blender, one file a frame.

Formats (each file holds the living particles of one frame, every array of
:class:`pywgsmoke.sim.ParticleState` per point):

- ``vtp``: VTK XML PolyData, one vertex cell a point, raw binary appended data; with a
  ``particles.pvd`` time file that ParaView opens as one time series.
- ``vtu``: the same as a VTK XML UnstructuredGrid of vertex cells with the arrays inline in
  base64, for readers without PolyData (meshio), also with ``particles.pvd``.
- ``ply``: binary little-endian PLY, one vertex a particle, no faces: plyfile reads every
  property, Blender imports a point cloud (its version 4 importer can keep the properties
  past x y z as float attributes).

Point data: every array of :class:`pywgsmoke.sim.ParticleState` but the positions (world m),
named as there, except ``index``, which the files call ``slot`` (the ParticlePool slot, stable
from emission to death): ``velocity`` (m/s), ``force`` (internal SPH force density, N/m^3),
``density`` (kg/m^3), ``pressure`` (Pa), ``lifetime`` (remaining, s), and the others the
simulation keeps (ParticleState says their units). A new array of ParticleState is exported
without a change here.

A new output folder appears whole when the export ends (pywgsmoke.outputs.AtomicFolder); an
existing folder must be empty, or hold only an earlier export that ``overwrite`` replaces.
"""

from __future__ import annotations

import base64
import dataclasses
import re
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .errors import ParameterError
from .outputs import AtomicFolder, free_bytes

FORMATS = ("vtp", "vtu", "ply")
#: The time file of the VTK formats.
PVD_NAME = "particles.pvd"



def point_data(state) -> list[tuple[str, np.ndarray]]:
    """(name in the files, little-endian array) for every ParticleState array but position."""
    names = [f.name for f in dataclasses.fields(state) if f.name not in ("position", "index")]
    out = []
    for name in [*names, "index"]:  # the slot last: it is bookkeeping, not physics
        values = np.asarray(getattr(state, name))
        out.append(("slot" if name == "index" else name,
                    np.ascontiguousarray(values, values.dtype.newbyteorder("<"))))
    return out


#: Files an earlier export leaves (the legacy .vtk included), which ``overwrite`` replaces.
_EXPORT_FILE = re.compile(r"frame_\d{5,}\.(vtp|vtu|ply|vtk)|particles\.pvd")


def frame_name(frame: int, fmt: str) -> str:
    return f"frame_{frame:05d}.{fmt}"


# --------------------------------------------------------------------------------------------
# VTK XML


_VTK_TYPES = {"f4": "Float32", "f8": "Float64", "u4": "UInt32", "i4": "Int32", "i8": "Int64",
              "u1": "UInt8"}


def _vtk_type(a: np.ndarray) -> str:
    return _VTK_TYPES[a.dtype.str[1:]]


def vtk_xml(state, kind: str = "PolyData") -> tuple[list[bytes], int]:
    """A VTK XML file (``kind`` "PolyData" or "UnstructuredGrid") of ``state``: its chunks
    and their total size in bytes. UInt64 block headers, little-endian.

    PolyData keeps its arrays as raw appended data. The UnstructuredGrid (the file for
    meshio) holds them inline in base64, header and data encoded together: meshio 5.3's
    reader of raw appended data finds arrays by offsets it rewrites as it goes, and swaps
    two arrays whenever a rewritten offset equals one still to come.
    """
    n = len(state)
    arrays = [(name, a, a.shape[1] if a.ndim == 2 else 1) for name, a in point_data(state)]
    points = np.ascontiguousarray(state.position, dtype="<f4")
    connectivity = np.arange(n, dtype="<i8")
    offsets = np.arange(1, n + 1, dtype="<i8")
    appended = kind == "PolyData"
    blocks, xml = [], []
    offset = 0

    def array(name: str, data: np.ndarray, comps: int) -> str:
        nonlocal offset
        head = (f'<DataArray type="{_vtk_type(data)}" Name={quoteattr(name)} '
                f'NumberOfComponents="{comps}"')
        block = np.array([data.nbytes], "<u8").tobytes() + data.tobytes()
        if not appended:
            return f'{head} format="binary">{base64.b64encode(block).decode()}</DataArray>'
        blocks.append(block)
        offset += len(block)
        return f'{head} format="appended" offset="{offset - len(block)}"/>'

    scalars = next(name for name, _, comps in arrays if comps == 1)
    xml.append(f'      <PointData Scalars="{scalars}" Vectors="velocity">')
    xml += [f"        {array(name, data, comps)}" for name, data, comps in arrays]
    xml += ["      </PointData>", "      <Points>",
            f"        {array('Points', points, 3)}", "      </Points>"]
    cells = "Verts" if kind == "PolyData" else "Cells"
    xml += [f"      <{cells}>", f"        {array('connectivity', connectivity, 1)}",
            f"        {array('offsets', offsets, 1)}"]
    if kind == "UnstructuredGrid":
        xml.append(f"        {array('types', np.ones(n, dtype='u1'), 1)}")  # VTK_VERTEX
    xml.append(f"      </{cells}>")
    counts = (f'NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
              'NumberOfStrips="0" NumberOfPolys="0"' if kind == "PolyData"
              else f'NumberOfPoints="{n}" NumberOfCells="{n}"')
    head = "\n".join([
        '<?xml version="1.0"?>',
        f'<VTKFile type="{kind}" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt64">',
        f"  <{kind}>", f"    <Piece {counts}>", *xml, "    </Piece>", f"  </{kind}>", ""])
    if not appended:
        chunks = [(head + "</VTKFile>\n").encode()]
    else:
        chunks = [(head + '  <AppendedData encoding="raw">\n   _').encode(), *blocks,
                  b"\n  </AppendedData>\n</VTKFile>\n"]
    return chunks, sum(len(c) for c in chunks)


def pvd(entries) -> bytes:
    """A ParaView time file for ``(time_s, file_name)`` entries."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">',
             "  <Collection>"]
    lines += [f'    <DataSet timestep="{t:.9g}" group="" part="0" file={quoteattr(name)}/>'
              for t, name in entries]
    lines += ["  </Collection>", "</VTKFile>", ""]
    return "\n".join(lines).encode()


# --------------------------------------------------------------------------------------------
# PLY

#: PLY names of the vector arrays' components (others: name_x, name_y, name_z).
PLY_VECTOR_NAMES = {"position": ("x", "y", "z"), "velocity": ("vx", "vy", "vz"),
                    "force": ("fx", "fy", "fz")}
_PLY_TYPES = {"f4": "float", "f8": "double", "u4": "uint", "i4": "int", "u1": "uchar"}


def ply_properties(state) -> list[tuple[str, np.ndarray]]:
    """(PLY vertex property, column) for every array, x y z first."""
    columns = []
    for name, a in [("position", np.ascontiguousarray(state.position, "<f4")),
                    *point_data(state)]:
        if a.ndim == 2:
            names = PLY_VECTOR_NAMES.get(name, tuple(f"{name}_{c}" for c in "xyz"))
            columns += [(names[i], a[:, i]) for i in range(a.shape[1])]
        else:
            columns.append((name, a))
    return columns


def ply(state, comment: str = "pywgsmoke particles") -> tuple[list[bytes], int]:
    """A binary little-endian PLY of ``state``: its chunks and their total size in bytes."""
    n = len(state)
    columns = ply_properties(state)
    data = np.empty(n, np.dtype([(name, c.dtype) for name, c in columns]))
    for name, c in columns:
        data[name] = c
    header = ["ply", "format binary_little_endian 1.0",
              f"comment {comment.replace(chr(10), ' ')}",
              "comment units: x y z m, vx vy vz m/s, fx fy fz N/m^3, density kg/m^3, "
              "pressure Pa, lifetime s; slot: ParticlePool slot; the rest: pywgsmoke ParticleState",
              f"element vertex {n}"]
    header += [f"property {_PLY_TYPES[c.dtype.str[1:]]} {name}" for name, c in columns]
    header.append("end_header")
    chunks = [("\n".join(header) + "\n").encode(), data.tobytes()]
    return chunks, sum(len(c) for c in chunks)


def _frame_chunks(state, fmt: str, comment: str):
    if fmt == "ply":
        return ply(state, comment)
    return vtk_xml(state, "PolyData" if fmt == "vtp" else "UnstructuredGrid")


def write_frame(path, state, fmt: str | None = None, comment: str = "pywgsmoke particles"):
    """One frame's particles into ``path`` (the format from its suffix unless ``fmt``)."""
    from .outputs import verify_size, write_file

    path = Path(path)
    fmt = fmt or path.suffix[1:].lower()
    if fmt not in FORMATS:
        raise ParameterError(f"{path}: unknown export format {fmt!r}; use {', '.join(FORMATS)}")
    chunks, size = _frame_chunks(state, fmt, comment)
    return write_file(path, chunks, verify_size(size))


# --------------------------------------------------------------------------------------------
# A whole export


def bytes_per_frame(particles: int, fmt: str) -> int:
    """Largest file a frame of ``particles`` living particles gives, bytes: every field of a
    pool slot, the slot number and (VTK) the vertex cells."""
    from .sim.layout import PARTICLE_DTYPE

    per = PARTICLE_DTYPE.itemsize + 4 + {"vtp": 16, "vtu": 17}.get(fmt, 0)
    return particles * per + 4096


def open_folder(output, overwrite: bool = False, need_bytes: int = 0,
                what: str | None = None) -> AtomicFolder:
    """The folder an export writes: ParameterError for an existing folder that holds anything
    but an earlier export, or an earlier export without ``overwrite``, and where it cannot
    be written or has less than ``need_bytes`` free."""
    output = Path(output)
    what = what or f"--output={output}"
    stale = []
    if output.is_dir():
        # Hidden temporaries of a killed run are not content (nor touched).
        entries = [p for p in output.iterdir()
                   if not (p.name.startswith(".") and p.name.endswith(".part"))]
        foreign = sorted(p.name for p in entries if not _EXPORT_FILE.fullmatch(p.name))
        if foreign:
            raise ParameterError(
                f"{what}: the folder holds other files ({', '.join(foreign[:3])}"
                f"{', ...' if len(foreign) > 3 else ''}): export into a new or empty folder")
        if entries and not overwrite:
            raise ParameterError(
                f"{what}: the folder holds an earlier export ({len(entries)} files): pass "
                "--overwrite to replace it, or export into a new folder")
        stale = entries
    folder = AtomicFolder(output, what, stale=stale)
    if need_bytes and free_bytes(folder.path) < need_bytes:
        folder.discard()
        raise ParameterError(f"{what}: no space left for one frame ({need_bytes} bytes)")
    return folder


def export_frames(sim, frames: int, fps: float, output, fmt: str, progress=None, *,
                  overwrite: bool = False, stop=None) -> list[Path]:
    """Advance ``sim`` by 1/fps per frame and write each frame's particles into ``output``
    (a folder path, or an :class:`AtomicFolder` from :func:`open_folder`) as
    ``frame_00000.<fmt>``, with ``particles.pvd`` for the VTK formats; returns the frame
    paths. ``stop`` (pywgsmoke.stopping.StopRequests): end early, keeping the frames done.
    Nothing is in place until the end; any failure removes what was written."""
    if fmt not in FORMATS:
        raise ParameterError(f"format={fmt!r}: allowed {', '.join(FORMATS)}")
    folder = output if isinstance(output, AtomicFolder) else open_folder(output, overwrite)
    try:
        paths, times = [], []
        for frame in range(frames):
            if stop is not None and stop.requested:
                break
            sim.advance(1.0 / fps)
            state = sim.read_particles()
            name = frame_name(frame, fmt)
            chunks, size = _frame_chunks(state, fmt, f"pywgsmoke frame {frame} "
                                         f"t={sim.time:.4f} s")
            paths.append(folder.write(name, chunks, size))
            times.append((sim.time, name))
            if progress:
                progress(frame + 1)
        if fmt != "ply" and times:
            data = pvd(times)
            folder.write(PVD_NAME, [data], len(data))
        if not paths:
            folder.discard()
            return []
        folder.commit()
    except BaseException:
        folder.discard()
        raise
    return paths
