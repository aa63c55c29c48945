"""WGSL struct layout by the rules of the WGSL spec, read from WGSL text: the tests' own
reading, independent of :class:`pywgsmoke.gpu.hoststruct.HostStruct`, which makes the
declarations and dtypes from Python."""

from __future__ import annotations

import re

_SCALARS = {"f32": 4, "u32": 4, "i32": 4, "f16": 2}


def type_layout(text: str, structs: dict[str, tuple[int, int]]) -> tuple[int, int]:
    """(align, size) of a WGSL type expression."""
    text = text.strip()
    if text in _SCALARS:
        return _SCALARS[text], _SCALARS[text]
    match = re.fullmatch(r"atomic<\s*(\w+)\s*>", text)
    if match:
        return type_layout(match.group(1), structs)
    match = re.fullmatch(r"vec([234])<\s*(\w+)\s*>", text) or re.fullmatch(
        r"vec([234])([fiu])", text
    )
    if match:
        n = int(match.group(1))
        scalar = {"f": "f32", "i": "i32", "u": "u32"}.get(match.group(2), match.group(2))
        s = _SCALARS[scalar]
        return (2 * s if n == 2 else 4 * s), n * s
    match = re.fullmatch(r"mat([234])x([234])<\s*f32\s*>", text)
    if match:
        cols, rows = int(match.group(1)), int(match.group(2))
        col_align, _ = type_layout(f"vec{rows}<f32>", structs)
        return col_align, cols * col_align
    match = re.fullmatch(r"array<\s*(.+?)\s*,\s*(\d+)u?\s*>", text)
    if match:
        align, size = type_layout(match.group(1), structs)
        stride = -(-size // align) * align
        return align, stride * int(match.group(2))
    if text in structs:
        return structs[text]
    raise ValueError(f"unsupported WGSL type in layout check: {text!r}")


def wgsl_struct_layout(code: str, name: str) -> tuple[int, dict[str, tuple[int, int]]]:
    """Size of struct ``name`` in WGSL source ``code`` and {field: (offset, size)}.

    Handles scalars, vectors, matrices, atomics, fixed arrays and nested structs defined in the
    same source: enough for the host-shared structs of this project.
    """
    structs: dict[str, tuple[int, int]] = {}
    fields_of: dict[str, dict[str, tuple[int, int]]] = {}
    sizes: dict[str, int] = {}
    stripped = re.sub(r"//[^\n]*", "", code)
    for match in re.finditer(r"struct\s+(\w+)\s*\{(.*?)\}", stripped, re.S):
        sname, body = match.group(1), match.group(2)
        offset, struct_align = 0, 1
        fields: dict[str, tuple[int, int]] = {}
        # Fields are separated by commas at the top level of the body (not inside <...>).
        depth, current, parts = 0, "", []
        for ch in body:
            if ch == "<":
                depth += 1
            elif ch == ">":
                depth -= 1
            if ch == "," and depth == 0:
                parts.append(current)
                current = ""
            else:
                current += ch
        parts.append(current)
        for part in parts:
            part = re.sub(r"@\w+\([^)]*\)", "", part).strip()
            if not part:
                continue
            fname, ftype = (s.strip() for s in part.split(":", 1))
            align, size = type_layout(ftype, structs)
            offset = -(-offset // align) * align
            fields[fname] = (offset, size)
            offset += size
            struct_align = max(struct_align, align)
        size = -(-offset // struct_align) * struct_align
        structs[sname] = (struct_align, size)
        fields_of[sname] = fields
        sizes[sname] = size
    if name not in structs:
        raise KeyError(f"struct {name} not found in WGSL source")
    return sizes[name], fields_of[name]


def wgsl_struct_layouts(code: str) -> dict[str, tuple[int, int]]:
    """(align, size) of each struct declared in WGSL source ``code`` that this reading can lay
    out (scalars, vectors, matrices, fixed arrays of literal length, structs before it)."""
    stripped = re.sub(r"//[^\n]*", "", code)
    out = {}
    for name in re.findall(r"struct\s+(\w+)\s*\{", stripped):
        body = re.search(rf"struct\s+{name}\s*\{{(.*?)\}}", stripped, re.S).group(1)
        try:
            size, fields = wgsl_struct_layout(code, name)
            align = max((type_layout(part.split(":", 1)[1], out)[0]
                         for part in re.sub(r"@\w+\([^)]*\)", "", body).split(",")
                         if ":" in part), default=4)
        except (KeyError, ValueError):
            continue
        out[name] = (align, size)
    return out
