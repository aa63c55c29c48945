"""Particle export for ParaView and Blender: legacy VTK (binary) and PLY (binary).

Each file holds the living particles of one frame: position (world m), velocity (m/s),
density (kg/m^3), pressure (Pa) and remaining lifetime (s). Files are written to a temporary
name and renamed, so an interrupted export never leaves a half-written frame.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

FORMATS = ("vtk", "ply")


def _atomic_write(path: Path, chunks) -> None:
    tmp = path.with_name(f".{path.name}.part")
    try:
        with open(tmp, "wb") as f:
            for chunk in chunks:
                f.write(chunk)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_vtk(path, state, title: str = "pywgsmoke particles") -> None:
    """Legacy VTK POLYDATA, BINARY (big-endian, as the format requires), one vertex a point."""
    n = len(state)
    be = lambda a: np.ascontiguousarray(a, dtype=">f4").tobytes()  # noqa: E731
    cells = np.empty((n, 2), dtype=">i4")
    cells[:, 0] = 1
    cells[:, 1] = np.arange(n)
    title = title.replace("\n", " ")[:255]
    chunks = [
        f"# vtk DataFile Version 3.0\n{title}\nBINARY\nDATASET POLYDATA\n".encode(),
        f"POINTS {n} float\n".encode(), be(state.position), b"\n",
        f"VERTICES {n} {2 * n}\n".encode(), cells.tobytes(), b"\n",
        f"POINT_DATA {n}\n".encode(),
        b"VECTORS velocity float\n", be(state.velocity), b"\n",
    ]
    for name in ("density", "pressure", "lifetime"):
        chunks += [f"SCALARS {name} float 1\nLOOKUP_TABLE default\n".encode(),
                   be(getattr(state, name)), b"\n"]
    _atomic_write(Path(path), chunks)


PLY_PROPERTIES = ("x", "y", "z", "vx", "vy", "vz", "density", "pressure", "lifetime")


def write_ply(path, state, comment: str = "pywgsmoke particles") -> None:
    """PLY, binary little-endian, one vertex per particle with float properties
    x y z vx vy vz density pressure lifetime."""
    n = len(state)
    data = np.empty((n, len(PLY_PROPERTIES)), dtype="<f4")
    data[:, 0:3] = state.position
    data[:, 3:6] = state.velocity
    data[:, 6] = state.density
    data[:, 7] = state.pressure
    data[:, 8] = state.lifetime
    comment = comment.replace("\n", " ")
    header = ["ply", "format binary_little_endian 1.0", f"comment {comment}",
              f"element vertex {n}"]
    header += [f"property float {p}" for p in PLY_PROPERTIES]
    header.append("end_header")
    _atomic_write(Path(path), [("\n".join(header) + "\n").encode(), data.tobytes()])


def export_frames(sim, frames: int, fps: float, output: Path, fmt: str, progress=None) -> list:
    """Advance ``sim`` by 1/fps per frame and write each frame's particles into ``output``
    as ``frame_00000.<fmt>``; returns the paths written."""
    writer = {"vtk": write_vtk, "ply": write_ply}[fmt]
    output = Path(output)
    paths = []
    for frame in range(frames):
        sim.advance(1.0 / fps)
        state = sim.read_particles()
        path = output / f"frame_{frame:05d}.{fmt}"
        writer(path, state, f"pywgsmoke frame {frame} t={sim.time:.4f} s")
        paths.append(path)
        if progress:
            progress(frame + 1)
    return paths
