"""Particle export for ParaView, meshio and Blender, one file a frame.

Formats (each file holds the living particles of one frame, every array of
:class:`pywgsmoke.sim.ParticleState` per point):

- ``vtp``: VTK XML PolyData, one vertex cell a point, raw binary appended data; with a
  ``particles.pvd`` time file that ParaView opens as one time series.
- ``vtu``: the same as a VTK XML UnstructuredGrid of vertex cells, for readers without
  PolyData (meshio), also with ``particles.pvd``.
- ``ply``: binary little-endian PLY, one vertex a particle, no faces: plyfile reads every
  property, Blender imports a point cloud (its version 4 importer can keep the properties
  past x y z as float attributes).

Point data: ``velocity`` (m/s), ``force`` (internal SPH force density, N/m^3), ``density``
(kg/m^3), ``pressure`` (Pa), ``lifetime`` (remaining, s) and ``slot`` (the ParticlePool slot,
stable from emission to death); positions are world metres.

A new output folder appears whole when the export ends (pywgsmoke.outputs.AtomicFolder); an
existing folder must be empty, or hold only an earlier export that ``overwrite`` replaces.
"""

from __future__ import annotations

import re
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .errors import ParameterError
from .outputs import AtomicFolder, free_bytes

FORMATS = ("vtp", "vtu", "ply")
#: The time file of the VTK formats.
PVD_NAME = "particles.pvd"

#: Point data: name -> (ParticleState attribute, components).
POINT_DATA = {
    "velocity": ("velocity", 3), "force": ("force", 3), "density": ("density", 1),
    "pressure": ("pressure", 1), "lifetime": ("lifetime", 1), "slot": ("index", 1),
}

#: Files an earlier export leaves (the legacy .vtk included), which ``overwrite`` replaces.
_EXPORT_FILE = re.compile(r"frame_\d{5,}\.(vtp|vtu|ply|vtk)|particles\.pvd")


def frame_name(frame: int, fmt: str) -> str:
    return f"frame_{frame:05d}.{fmt}"


# --------------------------------------------------------------------------------------------
# VTK XML


def _vtk_type(a: np.ndarray) -> str:
    return {"f4": "Float32", "u4": "UInt32", "i8": "Int64", "u1": "UInt8"}[a.dtype.str[1:]]


def vtk_xml(state, kind: str = "PolyData") -> tuple[list[bytes], int]:
    """A VTK XML file (``kind`` "PolyData" or "UnstructuredGrid") of ``state``: its chunks
    and their total size in bytes. Raw appended data, UInt64 block headers, little-endian."""
    n = len(state)
    point_data = [(name, np.ascontiguousarray(getattr(state, attr), dtype="<u4" if
                   attr == "index" else "<f4"), comps)
                  for name, (attr, comps) in POINT_DATA.items()]
    points = np.ascontiguousarray(state.position, dtype="<f4")
    connectivity = np.arange(n, dtype="<i8")
    offsets = np.arange(1, n + 1, dtype="<i8")
    blocks, xml = [], []
    offset = 0

    def array(name: str, data: np.ndarray, comps: int) -> str:
        nonlocal offset
        blocks.append(data)
        tag = (f'<DataArray type="{_vtk_type(data)}" Name={quoteattr(name)} '
               f'NumberOfComponents="{comps}" format="appended" offset="{offset}"/>')
        offset += 8 + data.nbytes
        return tag

    scalars = next(name for name, _, comps in point_data if comps == 1)
    xml.append(f'      <PointData Scalars="{scalars}" Vectors="velocity">')
    xml += [f"        {array(name, data, comps)}" for name, data, comps in point_data]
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
        f"  <{kind}>", f"    <Piece {counts}>", *xml, "    </Piece>", f"  </{kind}>",
        '  <AppendedData encoding="raw">', "   _"])
    chunks = [head.encode()]
    for data in blocks:
        chunks += [np.array([data.nbytes], "<u8").tobytes(), data.tobytes()]
    chunks.append(b"\n  </AppendedData>\n</VTKFile>\n")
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

#: PLY vertex properties: name -> (ParticleState attribute, component or None, PLY type).
PLY_PROPERTIES = {
    "x": ("position", 0, "float"), "y": ("position", 1, "float"), "z": ("position", 2, "float"),
    "vx": ("velocity", 0, "float"), "vy": ("velocity", 1, "float"),
    "vz": ("velocity", 2, "float"),
    "fx": ("force", 0, "float"), "fy": ("force", 1, "float"), "fz": ("force", 2, "float"),
    "density": ("density", None, "float"), "pressure": ("pressure", None, "float"),
    "lifetime": ("lifetime", None, "float"), "slot": ("index", None, "uint"),
}
_PLY_DTYPES = {"float": "<f4", "uint": "<u4"}


def ply(state, comment: str = "pywgsmoke particles") -> tuple[list[bytes], int]:
    """A binary little-endian PLY of ``state``: its chunks and their total size in bytes."""
    n = len(state)
    dtype = np.dtype([(name, _PLY_DTYPES[t]) for name, (_, _, t) in PLY_PROPERTIES.items()])
    data = np.empty(n, dtype)
    for name, (attr, comp, _) in PLY_PROPERTIES.items():
        values = getattr(state, attr)
        data[name] = values if comp is None else values[:, comp]
    header = ["ply", "format binary_little_endian 1.0",
              f"comment {comment.replace(chr(10), ' ')}",
              "comment units: x y z m, vx vy vz m/s, fx fy fz N/m^3, density kg/m^3, "
              "pressure Pa, lifetime s; slot: ParticlePool slot",
              f"element vertex {n}"]
    header += [f"property {t} {name}" for name, (_, _, t) in PLY_PROPERTIES.items()]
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
    """Largest file a frame of ``particles`` living particles gives, bytes."""
    per = 4 * sum(c for _, c in POINT_DATA.values()) + 12 + (17 if fmt == "vtu" else 16)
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
