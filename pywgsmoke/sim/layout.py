"""The GPU buffers of the simulation as numpy dtypes, defined once.

Each dtype mirrors a WGSL struct of ``wgsl/sim/common.wgsl``; ``tests/test_layout.py`` parses the
WGSL and checks sizes and offsets against these dtypes with WGSL's alignment rules
(:func:`wgsl_struct_layout`).

Buffers (all sized for ``capacity`` particles unless noted):

- ParticlePool: ``PARTICLE_DTYPE`` per slot; a slot keeps its particle from emission to death.
- ParticlePoolSorted: ``SORTED_DTYPE`` per particle in grid order (position, density,
  velocity, pressure).
- DeadList: u32 slot indices; ``Counters.dead`` says how many are valid.
- GridList: two u32 arrays, keys (cell index) and values (ParticlePool slot); ``Counters.grid``.
- SortList: two u32 arrays for drawing (key = mapped half-vector depth, value = slot) with
  their counter; the renderer owns them (``pywgsmoke/render/sorting.py``), since the
  simulation knows nothing of drawing.
- StartIndexList: num_cells + 1 u32, where each cell starts in the sorted GridList (dense: an
  empty cell starts where the next one does; the last entry is the count), so cell c holds
  GridList[starts[c] .. starts[c + 1]).
"""

from __future__ import annotations

import re

import numpy as np

_V3 = ("<f4", (3,))

PARTICLE_DTYPE = np.dtype(
    [
        ("position", *_V3),
        ("density", "<f4"),
        ("velocity", *_V3),
        ("pressure", "<f4"),
        ("force", *_V3),
        ("lifetime", "<f4"),
        ("temperature", "<f4"),
        ("smoke", "<f4"),
        ("age", "<f4"),
        ("material", "<u4"),
    ]
)
assert PARTICLE_DTYPE.itemsize == 64

# ParticlePoolSorted's record (SortedParticle in wgsl/sim/particle.wgsl): a particle in grid order
# as the SPH passes use it; its force and lifetime stay in ParticlePool.
SORTED_DTYPE = np.dtype(
    [
        ("position", *_V3),
        ("density", "<f4"),
        ("velocity", *_V3),
        ("pressure", "<f4"),
    ]
)
assert SORTED_DTYPE.itemsize == 32

COUNTERS_DTYPE = np.dtype(
    [
        ("dead", "<u4"),
        ("grid", "<u4"),
        ("emit_take", "<u4"),
        ("emit_base", "<u4"),
        ("emitted", "<u4"),
        ("killed", "<u4"),
        ("high_water", "<u4"),
        ("dropped", "<u4"),
        ("groups", "<u4"),
        ("dense_groups", "<u4"),
        ("wide_groups", "<u4"),
        ("four_groups", "<u4"),
    ]
)

DISPATCH_ARGS_DTYPE = np.dtype([("x", "<u4"), ("y", "<u4"), ("z", "<u4"), ("count", "<u4")])

#: Invocations per workgroup of the simulation kernels (SIM_WORKGROUP in common.wgsl).
SIM_WORKGROUP = 64
#: WebGPU's limit of workgroups per dispatch dimension; wider dispatches fold into y.
MAX_GROUPS_X = 65535

SIM_UNIFORMS_DTYPE = np.dtype(
    [
        ("domain_min", *_V3),
        ("cell_size", "<f4"),
        ("domain_max", *_V3),
        ("particle_mass", "<f4"),
        ("grid_dims", "<u4", (3,)),
        ("num_cells", "<u4"),
        ("gravity", *_V3),
        ("dt", "<f4"),
        ("wind", *_V3),
        ("rest_density", "<f4"),
        ("stiffness", "<f4"),
        ("viscosity", "<f4"),
        ("buoyancy", "<f4"),
        ("restitution", "<f4"),
        ("h", "<f4"),
        ("h2", "<f4"),
        ("poly6", "<f4"),
        ("spiky_grad", "<f4"),
        ("visc_lap", "<f4"),
        ("capacity", "<u4"),
        ("_pad6", "<u4"),
        ("_pad7", "<u4"),
        ("emitter_center", *_V3),
        ("emitter_radius", "<f4"),
        ("emitter_velocity", *_V3),
        ("emit_jitter", "<f4"),
        ("emitter_u", *_V3),
        ("lifetime", "<f4"),
        ("emitter_v", *_V3),
        ("lifetime_jitter", "<f4"),
        ("emit_count", "<u4"),
        ("emit_serial", "<u4"),
        ("seed", "<u4"),
        ("emit_layer_points", "<u4"),
        ("emit_age0", "<f4"),
        ("emit_layer_interval", "<f4"),
        ("emit_spacing", "<f4"),
        ("cell_reach", "<u4"),
        ("air_drag", "<f4"),
        ("emit_temperature", "<f4"),
        ("emit_cos_spread", "<f4"),
        ("thermal_expansion", "<f4"),
        ("air_velocity", *_V3),
        ("turbulence", "<f4"),
        ("noise_frequency", "<f4"),
        ("noise_weight0", "<f4"),
        ("noise_weight1", "<f4"),
        ("noise_seed0", "<u4"),
        ("noise_seed1", "<u4"),
        ("cooling_factor", "<f4"),
        ("smoke_factor", "<f4"),
        ("cooling", "<f4"),
        ("dissipation", "<f4"),
        ("fan_radius", "<f4"),
        ("fan_length", "<f4"),
        ("emit_cut", "<u4"),
        ("fan_position", *_V3),
        ("_pad4", "<f4"),
        ("fan_velocity", *_V3),
        ("_pad5", "<f4"),
    ]
)

#: The neighbour list (wgsl/sim/sph/lanes/search.wgsl), kept per density group in LIST_SLOTS vec4
#: of u32 a particle from the group's first sorted index f on: a group of two to four has up to
#: NEIGHBOUR_ENTRIES slots (the last a spare, so one fewer windows fit), each a window of
#: LIST_WINDOW candidates: (first sorted index, lane 0 | lane 1 << 16, first, lane 2 | lane 3 <<
#: 16), one neighbour bit per candidate and lane; a group of five to eight has up to
#: EIGHT_LANE_ENTRIES slots of two such vec4 (lanes 0-3, then 4-7); a particle alone in its group
#: has up to NEIGHBOUR_ENTRIES entries (first, bits), two to a vec4. Per sorted particle its
#: reference into the list, a vec2 of u32 (buffer "list_refs"): (LIST_SLOTS * f, count | lane << 8
#: | alone << 11 | eight lanes << 12 | slots << 16), LIST_OVERFLOW in the second when the list did
#: not fit and the force pass searches the grid.
NEIGHBOUR_ENTRIES = 12
LIST_WINDOW = 16
#: Slots of a group of more than four particles: two vec4 each, lanes 0-3 then 4-7.
EIGHT_LANE_ENTRIES = 15
LIST_SLOTS = 6
LIST_OVERFLOW = 0xFFFFFFFF
#: Particles in one vec4 of a density group's lanes (GROUP_SIZE in common.wgsl); a group has
#: two, up to eight particles of a cell or of a pair of x-neighbour cells (sim/grid/groups.wgsl).
GROUP_SIZE = 4

#: One emitter's share of a step (EmitterStep in wgsl/sim/emit.wgsl; emitter.StreamEmission
#: fills them): its centre at the step's start and end (world m), its shape (an index of
#: params.EMITTER_SHAPES), its particles [first, first + count) of the step's, the first
#: ``burst`` of them its burst's (emitted ``burst_age`` s before the step's end), the disc's
#: plane, velocity and outward speed (m/s), box half-extents and radius (m), the cosine of the
#: cone's half-angle, temperature (K), lifetime and its jitter (s), material index, and the
#: serial number of its first particle (its random stream).
EMITTER_DTYPE = np.dtype([
    ("center0", *_V3), ("shape", "<u4"),
    ("center1", *_V3), ("first", "<u4"),
    ("axis_u", *_V3), ("count", "<u4"),
    ("axis_v", *_V3), ("burst", "<u4"),
    ("velocity", *_V3), ("outward", "<f4"),
    ("size", *_V3), ("radius", "<f4"),
    ("cos_spread", "<f4"), ("burst_age", "<f4"), ("temperature", "<f4"), ("lifetime", "<f4"),
    ("lifetime_jitter", "<f4"), ("material", "<u4"), ("serial", "<u4"), ("_pad", "<u4"),
])
assert EMITTER_DTYPE.itemsize == 128

#: A sphere obstacle on the GPU (Sphere in wgsl/sim/common.wgsl): centre (world m), radius (m),
#: velocity (m/s).
SPHERE_DTYPE = np.dtype([("center", *_V3), ("radius", "<f4"), ("velocity", *_V3),
                         ("_pad", "<f4")])


def counters_offset(name: str) -> int:
    """Byte offset of a counter in the Counters buffer."""
    return COUNTERS_DTYPE.fields[name][1]


# --------------------------------------------------------------------------------------------
# WGSL struct layout, by the rules of the WGSL spec (section "Alignment and Size").

_SCALARS = {"f32": 4, "u32": 4, "i32": 4, "f16": 2}


def _type_layout(text: str, structs: dict[str, tuple[int, int]]) -> tuple[int, int]:
    """(align, size) of a WGSL type expression."""
    text = text.strip()
    if text in _SCALARS:
        return _SCALARS[text], _SCALARS[text]
    match = re.fullmatch(r"atomic<\s*(\w+)\s*>", text)
    if match:
        return _type_layout(match.group(1), structs)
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
        col_align, _ = _type_layout(f"vec{rows}<f32>", structs)
        return col_align, cols * col_align
    match = re.fullmatch(r"array<\s*(.+?)\s*,\s*(\d+)u?\s*>", text)
    if match:
        align, size = _type_layout(match.group(1), structs)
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
            align, size = _type_layout(ftype, structs)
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


def dtype_layout(dtype: np.dtype) -> tuple[int, dict[str, tuple[int, int]]]:
    """The same description for a numpy structured dtype."""
    fields = {
        fname: (offset, dt.itemsize) for fname, (dt, offset, *_) in dtype.fields.items()
    }
    return dtype.itemsize, fields
