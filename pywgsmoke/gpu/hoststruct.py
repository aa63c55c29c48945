"""Structs and constants shared by Python and WGSL, declared once in Python.

A :class:`HostStruct` lists its fields by WGSL type; the numpy dtype (with the padding WGSL's
alignment rules put between fields) and the WGSL declaration are both made from that list, so
the two cannot disagree. Generated WGSL reaches the shaders as include files: a name under
``gen/`` in an ``#include`` line is produced by the Python function :data:`GENERATED` maps it
to (``pywgsmoke.gpu.shaders.load_source``), not read from disk.

Alignment and size follow the WGSL spec's "Alignment and Size" table for the host-shareable
types this package uses: 32-bit scalars, vectors, ``mat4x4<f32>``, fixed arrays and nested
structs.
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass

import numpy as np

_SCALARS = {"f32": "<f4", "u32": "<u4", "i32": "<i4"}

#: include name -> "module:function" returning its WGSL text. Imported on first use, so the
#: shader loader does not depend on the modules that declare the layouts.
GENERATED: dict[str, str] = {
    "gen/particle.wgsl": "pywgsmoke.sim.layout:particle_wgsl",
    "gen/sim_layout.wgsl": "pywgsmoke.sim.layout:sim_layout_wgsl",
    "gen/lanes.wgsl": "pywgsmoke.sim.lanes:lanes_wgsl",
    "gen/scan.wgsl": "pywgsmoke.gpu.scan:scan_wgsl",
    "gen/sort.wgsl": "pywgsmoke.gpu.sort:sort_wgsl",
    "gen/frame.wgsl": "pywgsmoke.render.frame:wgsl_include",
}


@dataclass(frozen=True)
class _Type:
    wgsl: str
    align: int
    size: int
    dtype: object  # numpy format: "<f4", ("<f4", (3,)), or a structured dtype


def _array_stride(t: _Type) -> int:
    return -(-t.size // t.align) * t.align


def wgsl_type(text: str, structs: dict[str, HostStruct] | None = None) -> _Type:
    """Alignment, size and numpy format of a WGSL type such as ``vec3<f32>`` or
    ``array<Sphere, 16>`` (``structs`` names the HostStructs it may contain)."""
    text = text.strip()
    structs = structs or {}
    if text in _SCALARS:
        return _Type(text, 4, 4, _SCALARS[text])
    match = re.fullmatch(r"vec([234])<(f32|u32|i32)>", text)
    if match:
        n, scalar = int(match.group(1)), _SCALARS[match.group(2)]
        return _Type(text, 8 if n == 2 else 16, 4 * n, (scalar, (n,)))
    match = re.fullmatch(r"atomic<(u32|i32)>", text)
    if match:
        return _Type(text, 4, 4, _SCALARS[match.group(1)])
    if text == "mat4x4<f32>":
        return _Type(text, 16, 64, ("<f4", (4, 4)))
    match = re.fullmatch(r"array<\s*(.+?)\s*,\s*(\d+)u?\s*>", text)
    if match:
        inner, count = wgsl_type(match.group(1), structs), int(match.group(2))
        base = inner.dtype if isinstance(inner.dtype, np.dtype) else np.dtype(inner.dtype)
        if _array_stride(inner) != base.itemsize:
            raise ValueError(f"{text}: element stride {_array_stride(inner)} is not its numpy "
                             f"size {base.itemsize}; pad the element type")
        return _Type(text, inner.align, _array_stride(inner) * count, (base, (count,)))
    if text in structs:
        s = structs[text]
        return _Type(text, s.align, s.size, s.dtype)
    raise ValueError(f"WGSL type {text!r} is not one a host struct may hold")


class HostStruct:
    """A struct shared by the host and the shaders.

    ``fields``: (name, WGSL type, comment) each, in order. ``nested``: HostStructs a field's
    type may name. ``dtype`` is the matching numpy structured dtype (padding between fields
    left unnamed), ``wgsl()`` the declaration with each comment beside its field.
    """

    def __init__(self, name: str, fields, doc: str = "", nested=()):
        self.name, self.doc = name, doc
        self.fields = tuple((f[0], f[1], f[2] if len(f) > 2 else "") for f in fields)
        structs = {s.name: s for s in nested}
        self.nested = tuple(nested)
        names, formats, offsets = [], [], []
        offset, align = 0, 4
        for fname, ftype, _ in self.fields:
            if fname in names:
                raise ValueError(f"{name}.{fname}: declared twice")
            t = wgsl_type(ftype, structs)
            offset = -(-offset // t.align) * t.align
            names.append(fname)
            formats.append(t.dtype)
            offsets.append(offset)
            offset += t.size
            align = max(align, t.align)
        self.align = align
        self.size = -(-offset // align) * align
        self.dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets,
                               "itemsize": self.size})

    def wgsl(self) -> str:
        lines = [f"// {line}" for line in self.doc.splitlines()]
        lines.append(f"struct {self.name} {{")
        width = max(len(f"    {n}: {t},") for n, t, _ in self.fields)
        for fname, ftype, comment in self.fields:
            decl = f"    {fname}: {ftype},"
            lines.append(f"{decl:<{width}}  // {comment}" if comment else decl)
        lines.append("}")
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Const:
    """A WGSL ``const`` with its Python value: ``kind`` is "u32", "i32", "f32" or "bool"."""

    name: str
    value: object
    kind: str = "u32"
    doc: str = ""

    def wgsl(self) -> str:
        if self.kind == "u32":
            value = int(self.value)
            if not 0 <= value <= 0xFFFFFFFF:
                raise ValueError(f"{self.name}={value}: not a u32")
            text = f"{value:#x}u" if value > 0xFFFF else f"{value}u"
        elif self.kind == "i32":
            text = f"{int(self.value)}i"
        elif self.kind == "f32":
            text = str(np.float32(self.value))  # the shortest text float32 reads back
            if "e" not in text and "." not in text:
                text += ".0"
        elif self.kind == "bool":
            text = "true" if self.value else "false"
        else:
            raise ValueError(f"{self.name}: unknown const kind {self.kind!r}")
        doc = f"// {self.doc}\n" if self.doc else ""
        return f"{doc}const {self.name}: {self.kind} = {text};\n"


def wgsl_text(*items) -> str:
    """One generated include: the given HostStructs and Consts in order."""
    head = "// Generated from Python (pywgsmoke.gpu.hoststruct); edit the declaration there.\n"
    return head + "\n".join(item.wgsl() for item in items)


def generated(name: str) -> str | None:
    """The WGSL text of generated include ``name``, or None when it is not a generated one."""
    target = GENERATED.get(name)
    if target is None:
        return None
    module, function = target.split(":")
    return getattr(importlib.import_module(module), function)()
