"""The simulation's records: generated from one declaration each (pywgsmoke.sim.layout), laid
out for the vec4 views the shaders take of them, and filled from the parameters."""

import numpy as np
from wgsl_layout import wgsl_struct_layout

from pywgsmoke.gpu import load_source
from pywgsmoke.sim import layout


def test_the_shaders_declare_the_generated_records():
    code = load_source("sim/emit.wgsl").code
    for struct in (layout.PARTICLE, layout.SORTED_PARTICLE, layout.COUNTERS,
                   layout.DISPATCH_ARGS, layout.SIM_UNIFORMS, layout.SPHERE,
                   layout.EMITTER_STEP):
        assert code.count(f"struct {struct.name} {{") == 1, struct.name
        size, _ = wgsl_struct_layout(code, struct.name)
        assert size == struct.dtype.itemsize, struct.name
    # The renderer's shaders get the particle records alone: it declares its own consts.
    render = load_source("render/half_keys.wgsl").code
    assert "struct Particle {" in render and "MAX_SPHERES" not in load_source(
        "sim/particle.wgsl").code


def test_layout_rules_catch_a_misaligned_vec3():
    # A vec3 after a lone f32 is aligned to 16 in WGSL: the checker must see that.
    size, fields = wgsl_struct_layout("struct S { a: f32, b: vec3<f32>, }", "S")
    assert fields["b"] == (16, 12)
    assert size == 32


def test_the_switches_stay_pipeline_constants():
    code = load_source("sim/common.wgsl").code
    for name in ("WALLS", "CLAMP_PRESSURE", "SPHERE_COUNT", "TURBULENCE", "EMIT_STREAM",
                 "EMITTER_COUNT"):
        assert f"override {name}:" in code
    lanes = load_source("sim/sph/lanes/density.wgsl").code
    for name in ("NEIGHBOUR_LIST", "WIDE_CELL", "FOUR_LANES"):
        assert f"override {name}:" in lanes
    from pywgsmoke.sim.params import EMITTER_SHAPES
    assert EMITTER_SHAPES == ("disc", "sphere", "box")  # emit.wgsl's shape indices 0, 1, 2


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
    size, fields = wgsl_struct_layout(code, "Particle")
    assert size == 64 and {k: v[0] for k, v in fields.items()} == offsets
    sd = layout.SORTED_DTYPE
    sorted_offsets = {name: sd.fields[name][1] for name in sd.names}
    assert sorted_offsets == {k: offsets[k] for k in ("position", "density", "velocity",
                                                      "pressure")}
    size, fields = wgsl_struct_layout(code, "SortedVec4s")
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


def test_every_uniform_is_filled():
    # Parameters with every term on: a SimUniforms field left at zero is one the fill missed
    # (a SimParams field renamed, say). The fan's are Simulation.set_fan's; the GridFrame's
    # the GPU's (grid_fit), apart from the cell size it starts from.
    from pywgsmoke.sim.emitter import EmissionStep
    from pywgsmoke.sim.params import SimParams
    from pywgsmoke.sim.uniforms import COPIED, parameter_block, step_block

    p = SimParams(wind=(0.1, 0.2, 0.3), gravity=(0.5, -9.81, 0.25), air_drag=2.0,
                  turbulence=0.3, cooling=0.5, dissipation=0.1, seed=7, emit_jitter=0.2,
                  thermal_expansion=0.003, emit_temperature=50.0, buoyancy=1.5,
                  emit_velocity=(0.3, 1.0, 0.2), emit_spread=10.0, lifetime_jitter=0.5,
                  inversion_lapse=10.0, entrainment=0.5)
    u = step_block(parameter_block(p, 4096, 37), p, 1.25, 1 / 120,
                   EmissionStep(17, 99, 0.001, 0.02, cut=3))
    gpu_written = set(layout.GRID_FRAME_DTYPE.names)
    unfilled = [name for name in u.dtype.names
                if not np.any(u[name]) and not name.startswith("fan_")
                and name not in gpu_written]
    assert not unfilled
    for name in COPIED:
        np.testing.assert_allclose(u[name], np.asarray(getattr(p, name), u[name].dtype))
