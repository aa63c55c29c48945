"""Every host-shared struct: the numpy dtype and the WGSL struct agree on size and offsets."""

import pytest

from pywgsmoke.gpu import load_source
from pywgsmoke.sim import layout

STRUCTS = [
    ("Particle", layout.PARTICLE_DTYPE, "sim/common.wgsl"),
    ("SortedParticle", layout.SORTED_DTYPE, "sim/common.wgsl"),
    ("Counters", layout.COUNTERS_DTYPE, "sim/common.wgsl"),
    ("DispatchArgs", layout.DISPATCH_ARGS_DTYPE, "sim/common.wgsl"),
    ("SimUniforms", layout.SIM_UNIFORMS_DTYPE, "sim/common.wgsl"),
    ("Sphere", layout.SPHERE_DTYPE, "sim/common.wgsl"),
    ("EmitterStep", layout.EMITTER_DTYPE, "sim/emit.wgsl"),
]


@pytest.mark.parametrize("name,dtype,path", STRUCTS, ids=[s[0] for s in STRUCTS])
def test_dtype_matches_wgsl(name, dtype, path):
    code = load_source(path).code
    wgsl_size, wgsl_fields = layout.wgsl_struct_layout(code, name)
    np_size, np_fields = layout.dtype_layout(dtype)
    assert list(wgsl_fields) == list(np_fields), "field names or order differ"
    assert wgsl_fields == np_fields
    assert wgsl_size == np_size


def test_particle_is_sixteen_words():
    assert layout.PARTICLE_DTYPE.itemsize == 16 * 4


def test_layout_rules_catch_a_misaligned_vec3():
    # A vec3 after a lone f32 is aligned to 16 in WGSL: the checker must see that.
    size, fields = layout.wgsl_struct_layout("struct S { a: f32, b: vec3<f32>, }", "S")
    assert fields["b"] == (16, 12)
    assert size == 32


def test_wgsl_constants_match_python():
    code = load_source("sim/common.wgsl").code
    assert f"SIM_WORKGROUP: u32 = {layout.SIM_WORKGROUP}u" in code
    # The switches sim.py passes as pipeline constants are declared there.
    for name in ("OPEN_TOP", "CLAMP_PRESSURE", "NEIGHBOUR_LIST", "SPHERE_COUNT"):
        assert f"override {name}:" in code
    sph = load_source("sim/sph/lanes/search.wgsl").code
    assert f"NEIGHBOUR_ENTRIES: u32 = {layout.NEIGHBOUR_ENTRIES}u" in sph
    assert f"LIST_OVERFLOW: u32 = {layout.LIST_OVERFLOW:#x}u" in sph
    assert f"LIST_WINDOW: u32 = {layout.LIST_WINDOW}u" in sph
    assert f"EIGHT_LANE_ENTRIES: u32 = {layout.EIGHT_LANE_ENTRIES}u" in sph
    assert f"GROUP_SIZE: u32 = {layout.GROUP_SIZE}u" in code
    from pywgsmoke.sim.params import MAX_SPHERES
    assert f"MAX_SPHERES: u32 = {MAX_SPHERES}u" in code
    assert f"MAX_SPHERES: u32 = {MAX_SPHERES}u" in load_source("render/frame.wgsl").code
    from pywgsmoke.sim.params import EMITTER_SHAPES, MAX_EMITTERS
    assert f"MAX_EMITTERS: u32 = {MAX_EMITTERS}u" in code
    assert EMITTER_SHAPES == ("disc", "sphere", "box")  # emit.wgsl's shape indices 0, 1, 2
    assert f"MAX_GROUPS_X: u32 = {layout.MAX_GROUPS_X}u" in code
    from pywgsmoke.scan import BLOCK
    assert f"SCAN_BLOCK: u32 = {BLOCK}u" in load_source("scan.wgsl").code


def test_particle_is_four_vec4s_for_the_vec4_views():
    # integrate.wgsl writes ParticlePool as (position, density), (velocity, pressure),
    # (force, lifetime), (temperature, smoke, age, material); the SPH passes read
    # ParticlePoolSorted as its first two (SortedVec4s).
    d = layout.PARTICLE_DTYPE
    assert d.itemsize == 64
    offsets = {name: d.fields[name][1] for name in d.names}
    assert offsets == {"position": 0, "density": 12, "velocity": 16, "pressure": 28,
                       "force": 32, "lifetime": 44, "temperature": 48, "smoke": 52, "age": 56,
                       "material": 60}
    code = load_source("sim/particle.wgsl").code
    size, fields = layout.wgsl_struct_layout(code, "Particle")
    assert size == 64 and {k: v[0] for k, v in fields.items()} == offsets
    sd = layout.SORTED_DTYPE
    sorted_offsets = {name: sd.fields[name][1] for name in sd.names}
    assert sorted_offsets == {k: offsets[k] for k in ("position", "density", "velocity",
                                                      "pressure")}
    size, fields = layout.wgsl_struct_layout(code, "SortedVec4s")
    assert size == layout.SORTED_DTYPE.itemsize == 32
    assert fields == {"position_density": (0, 16), "velocity_pressure": (16, 16)}


def test_every_wgsl_struct_is_defined_once():
    import re

    from pywgsmoke.gpu import shader_dir

    where: dict[str, list[str]] = {}
    root = shader_dir()
    for path in sorted(root.rglob("*.wgsl")):
        for name in re.findall(r"^\s*struct\s+(\w+)", path.read_text(), re.M):
            where.setdefault(name, []).append(str(path.relative_to(root)))
    twice = {name: files for name, files in where.items() if len(files) > 1}
    assert not twice, f"structs defined in more than one file: {twice}"
