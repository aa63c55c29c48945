"""The simulation's GPU records and shared constants, declared once.

Each record is a :class:`~pywgsmoke.gpu.hoststruct.HostStruct`: its numpy dtype (``*_DTYPE``
below, WGSL's alignment padding left unnamed) and its WGSL struct are made from the same
field list, and the shaders include the WGSL as ``gen/particle.wgsl`` (Particle,
SortedParticle; the renderer includes it too) and ``gen/sim_layout.wgsl`` (the rest, with the
shared constants; ``wgsl/sim/common.wgsl`` includes it).

Buffers (all sized for ``capacity`` particles unless noted):

- ParticlePool: ``PARTICLE_DTYPE`` per slot; a slot keeps its particle from emission to death.
- ParticlePoolSorted: ``SORTED_DTYPE`` per particle in grid order (position, density,
  velocity, pressure), then ``sorted_heat_bytes(capacity)`` more: each particle's temperature
  excess T' (f32, K) in the same order, for the heat mixing between neighbours (written only
  while SimParams.heat_mixing > 0; in the same buffer because the lane path's grid_order_copy
  already binds WebGPU's 8 storage buffers).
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

from ..gpu.hoststruct import Const, HostStruct, wgsl_text

PARTICLE = HostStruct("Particle", [
    ("position", "vec3<f32>", "world space, m"),
    ("density", "f32", "kg/m^3 (eq. 2, self term included)"),
    ("velocity", "vec3<f32>", "m/s"),
    ("pressure", "f32", "Pa (eq. 6)"),
    ("force", "vec3<f32>", "internal force density f^p + f^v, N/m^3 (eqs. 5, 8)"),
    ("lifetime", "f32", "remaining life, s; <= 0 marks a free slot"),
    ("temperature", "f32", "excess over the ambient air, K"),
    ("smoke", "f32", "visible amount, 1 at emission, 0..1 as it dissipates"),
    ("age", "f32", "s since emission"),
    ("material", "u32", "the emitter's material index (0: the scene's smoke)"),
], doc="The ParticlePool record (ParticlePoolSorted has its own, below), shared by the\n"
       "simulation and the renderer.")

SORTED_PARTICLE = HostStruct("SortedParticle", [
    ("position", "vec3<f32>", "world space, m"),
    ("density", "f32", "kg/m^3 (written by the density pass)"),
    ("velocity", "vec3<f32>", "m/s"),
    ("pressure", "f32", "Pa (written by the density pass)"),
], doc="ParticlePoolSorted's record: what the SPH passes read and write of a particle in grid\n"
       "order (the force and the lifetime stay in ParticlePool: the force pass integrates each\n"
       "particle into its slot as soon as its force is summed, and reads the lifetime there).\n"
       "Two fields to a vec4, so a pass that reads both fields of a vec4 loads it as one\n"
       "(SortedVec4s); 32 bytes, where a whole Particle was 48, is a third less for the\n"
       "candidate loads to fetch.")

COUNTERS = HostStruct("Counters", [
    ("dead", "atomic<u32>", "DeadList[0, dead) holds the free slots"),
    ("grid", "atomic<u32>", "GridList entries written this frame"),
    ("emit_take", "atomic<u32>", "slots reserved for emission this frame"),
    ("emit_base", "atomic<u32>", "DeadList index of the first reserved slot"),
    ("emitted", "atomic<u32>", "particles emitted since the last reset"),
    ("killed", "atomic<u32>", "particles returned to DeadList since the last reset"),
    ("high_water", "atomic<u32>", "slots [0, high_water) are all ever handed out since the reset"),
    ("dropped", "atomic<u32>", "particles not emitted for want of free slots, since the reset"),
    ("groups", "atomic<u32>", "lane path: density groups of more than GROUP_SIZE"),
    ("dense_groups", "atomic<u32>", "lane path: groups whose list did not fit"),
    ("wide_groups", "atomic<u32>", "lane path: wide density groups"),
    ("four_groups", "atomic<u32>", "lane path: density groups of at most GROUP_SIZE"),
], doc="The simulation's atomic counters (the DeadList and GridList counters of the report; the\n"
       "SortList and its counter belong to the renderer), in one buffer so a single binding\n"
       "serves every stage. The last four are the lane path's lists of the step, zeroed\n"
       "together at its start (sim/lanes.py).")

DISPATCH_ARGS = HostStruct("DispatchArgs", [
    ("x", "u32", "workgroups"),
    ("y", "u32"),
    ("z", "u32"),
    ("count", "u32", "invocations wanted (particles, slots or groups)"),
], doc="Indirect dispatch arguments written on the GPU (dispatch_over in common.wgsl). A buffer\n"
       "each: a pass may use a buffer as INDIRECT only where it is bound read-only, and the\n"
       "counters are written by the passes that read these.")

SPHERE = HostStruct("Sphere", [
    ("center", "vec3<f32>", "world m"),
    ("radius", "f32", "m"),
    ("velocity", "vec3<f32>", "m/s; a sphere moved by the application pushes the smoke it meets"),
], doc="A sphere obstacle.")

SIM_UNIFORMS = HostStruct("SimUniforms", [
    # The fitted grid (GridFrame, the first 32 bytes): written on the GPU by grid_fit each
    # step and copied here before the grid is built.
    ("grid_lo", "vec3<i32>", "the grid's first cell, in cells of cell_size from grid_origin"),
    ("cell_size", "f32", "grid cell edge, m (h / cell_reach, or a multiple where coarsened)"),
    ("grid_dims", "vec3<u32>", "cells per axis"),
    ("num_cells", "u32"),
    ("grid_origin", "vec3<f32>", "world m: the corner every grid's cells are counted from "
     "(the box's lower corner)"),
    ("particle_mass", "f32", "kg"),
    ("box_min", "vec3<f32>", "the box's lower corner (its walls: WALLS), world m"),
    ("base_cell", "f32", "m: the finest cell edge, h / cell_reach"),
    ("box_max", "vec3<f32>", "upper corner, world m"),
    ("max_cells", "u32", "cells the grid's table holds"),
    ("release_min", "vec3<f32>", "world m: a particle outside [release_min, release_max) is "
     "released"),
    ("smoke_release", "f32", "a particle with less smoke is released (0: never)"),
    ("release_max", "vec3<f32>", "world m"),
    ("gravity", "vec3<f32>", "m/s^2"),
    ("dt", "f32", "s"),
    ("wind", "vec3<f32>", "external force density, N/m^3"),
    ("rest_density", "f32", "kg/m^3"),
    ("stiffness", "f32", "J (k of eq. 6)"),
    ("viscosity", "f32", "Pa s (mu of eq. 8)"),
    ("buoyancy", "f32", "b of eq. 9, dimensionless"),
    ("restitution", "f32", "collision velocity kept along the normal, 0..1"),
    ("h", "f32", "smoothing radius, m"),
    ("h2", "f32", "m^2"),
    ("poly6", "f32", "315 / (64 pi h^9)"),
    ("spiky_grad", "f32", "45 / (pi h^6)"),
    ("visc_lap", "f32", "45 / (pi h^6)"),
    ("capacity", "u32", "ParticlePool length"),
    ("emitter_center", "vec3<f32>", "world m"),
    ("emitter_radius", "f32", "m"),
    ("emitter_velocity", "vec3<f32>", "m/s"),
    ("emit_jitter", "f32", "position jitter, fraction of the lattice spacing"),
    ("emitter_u", "vec3<f32>", "unit vectors spanning the emitter disc"),
    ("lifetime", "f32", "s"),
    ("emitter_v", "vec3<f32>"),
    ("lifetime_jitter", "f32", "s, uniform +-"),
    ("emit_count", "u32", "particles requested this frame"),
    ("emit_serial", "u32", "particles requested before this frame (random stream id)"),
    ("seed", "u32"),
    ("emit_layer_points", "u32", "lattice points in one emitted layer"),
    ("emit_age0", "f32", "age at the end of this step of the frame's first layer, s"),
    ("emit_layer_interval", "f32", "s between layers"),
    ("emit_spacing", "f32", "lattice spacing of emitted particles, m"),
    ("cell_reach", "u32", "cells per h: a neighbour is at most this many cells away"),
    ("air_drag", "f32", "1/s: drag toward the air, a = air_drag (v_air - v) (0: none)"),
    ("emit_temperature", "f32", "K above ambient, of emitted smoke"),
    ("emit_cos_spread", "f32", "cosine of the emitted velocities' cone half-angle (stream)"),
    ("thermal_expansion", "f32", "1/K: Boussinesq buoyancy a = -g beta (T' - T_a)"),
    ("air_velocity", "vec3<f32>", "m/s: the wind and this step's gust"),
    ("turbulence", "f32", "m/s: the curl noise's speed scale"),
    ("noise_frequency", "f32", "1/m: 1 / the eddies' size"),
    ("noise_weight0", "f32", "weights of the two noise fields blended at this step"),
    ("noise_weight1", "f32"),
    ("noise_seed0", "u32", "seeds of those two fields (sim/noise.wgsl)"),
    ("noise_seed1", "u32"),
    ("cooling_factor", "f32", "exp(-cooling dt): a step's cooling of T'"),
    ("smoke_factor", "f32", "exp(-dissipation dt): a step's thinning of the smoke"),
    ("cooling", "f32", "1/s (emission: smoke cools from its moment of emission on)"),
    ("dissipation", "f32", "1/s (emission: smoke thins from its moment of emission on)"),
    ("fan_radius", "f32", "m: the fan's jet's radius (Simulation.set_fan)"),
    ("fan_length", "f32", "m: how far it blows"),
    ("emit_cut", "u32", "particles this step's emitters wanted beyond the pool's size"),
    ("fan_position", "vec3<f32>", "world m: where it blows from"),
    ("fan_velocity", "vec3<f32>", "m/s: the air's velocity on its axis (0: no fan)"),
    ("heat_mixing", "f32", "m^2/s: alpha of the heat mixing between neighbours"),
    ("entrainment", "f32", "the share of the ambient air's weight the mixing takes"),
    ("heat_air_weight", "f32", "m^4/kg: the ambient air's full weight in the mixing's sum, "
     "sum_j (h - r) / rho_j"),
    ("inversion_height", "f32", "world y, m: the ambient air is stratified above it"),
    ("inversion_lapse", "f32", "K/m: the ambient's excess T_a = lapse (y - height) above it"),
], doc="The uniform block every simulation kernel reads (sim/uniforms.py fills it). The sphere\n"
       "count and the switches are pipeline constants, not fields (common.wgsl says why).")

GRID_FRAME = HostStruct("GridFrame", [
    ("grid_lo", "vec3<i32>", "as SimUniforms.grid_lo"),
    ("cell_size", "f32", "m"),
    ("grid_dims", "vec3<u32>"),
    ("num_cells", "u32"),
], doc="The fitted grid as grid_fit writes it: the first fields of SimUniforms, copied there.")

GRID_FIT = HostStruct("GridFit", [
    ("lo_x", "atomic<i32>", "the particles' lowest cell, in cells of base_cell"),
    ("lo_y", "atomic<i32>"),
    ("lo_z", "atomic<i32>"),
    ("hi_x", "atomic<i32>", "and their highest"),
    ("hi_y", "atomic<i32>"),
    ("hi_z", "atomic<i32>"),
    ("scan_count", "u32", "num_cells + 1: the prefix scan's length this step"),
    ("coarsening", "u32", "cell_size / base_cell"),
    ("frame", "GridFrame", "the grid fitted to them (grid_fit)"),
], nested=(GRID_FRAME,), doc="The particles' bounds in cells (grid_bounds) and the grid fitted\n"
   "to them (grid_fit); Simulation resets the bounds before each step.")

EMITTER_STEP = HostStruct("EmitterStep", [
    ("center0", "vec3<f32>", "world m: the centre at the step's start"),
    ("shape", "u32", "an index of params.EMITTER_SHAPES: 0 disc, 1 sphere, 2 box"),
    ("center1", "vec3<f32>", "and at its end (a moving source leaves a trail)"),
    ("first", "u32", "its particles are [first, first + count) of the step's"),
    ("axis_u", "vec3<f32>", "unit vectors spanning a disc's plane"),
    ("count", "u32"),
    ("axis_v", "vec3<f32>"),
    ("burst", "u32", "the first `burst` of them are a burst, all of one moment"),
    ("velocity", "vec3<f32>", "m/s"),
    ("outward", "f32", "m/s away from the centre"),
    ("size", "vec3<f32>", "box half-extents, m"),
    ("radius", "f32", "disc or sphere radius, m"),
    ("cos_spread", "f32", "cosine of the velocity cone's half-angle"),
    ("burst_age", "f32", "s before the step's end that the burst left"),
    ("temperature", "f32", "K above ambient"),
    ("lifetime", "f32", "s"),
    ("lifetime_jitter", "f32", "s, uniform +-"),
    ("material", "u32"),
    ("serial", "u32", "serial number of its first particle this step (random stream)"),
    ("lobes", "f32", "0..0.95: the outward speed's and temperature's variation by direction"),
    ("lobe_seed", "u32", "hash the lobes' directions are drawn from"),
], doc="One emitter's share of a step (emitter.StreamEmission fills them, emit.wgsl reads them).")

PARTICLE_DTYPE = PARTICLE.dtype
SORTED_DTYPE = SORTED_PARTICLE.dtype
COUNTERS_DTYPE = COUNTERS.dtype
DISPATCH_ARGS_DTYPE = DISPATCH_ARGS.dtype
SPHERE_DTYPE = SPHERE.dtype
SIM_UNIFORMS_DTYPE = SIM_UNIFORMS.dtype
GRID_FRAME_DTYPE = GRID_FRAME.dtype
GRID_FIT_DTYPE = GRID_FIT.dtype
EMITTER_DTYPE = EMITTER_STEP.dtype

#: Invocations per workgroup of the simulation kernels.
SIM_WORKGROUP = 64
#: WebGPU's limit of workgroups per dispatch dimension; wider dispatches fold into y.
MAX_GROUPS_X = 65535
#: How far inside a wall simulate_particle puts a particle, m: the next grid build then sees
#: it inside the half-open domain.
WALL_GAP = 1e-5
#: A cell index or rank that is none (a particle not in the grid).
INVALID = 0xFFFFFFFF


def sorted_heat_bytes(capacity: int) -> int:
    """Bytes of ParticlePoolSorted's temperature array after its records: a f32 a particle,
    rounded up to whole vec4 (the shaders view the buffer as vec4)."""
    return 16 * -(-capacity // 4)


def counters_offset(name: str) -> int:
    """Byte offset of a counter in the Counters buffer."""
    return COUNTERS_DTYPE.fields[name][1]


def particle_wgsl() -> str:
    """``gen/particle.wgsl``: the particle records, which the renderer's shaders share."""
    return wgsl_text(PARTICLE, SORTED_PARTICLE)


def sim_layout_wgsl() -> str:
    """``gen/sim_layout.wgsl``: the rest of the simulation's records and its shared consts."""
    from .emitter import LOBE_COUNT, LOBE_SHARPNESS
    from .params import MAX_EMITTERS, MAX_SPHERES

    return wgsl_text(
        COUNTERS, SPHERE, DISPATCH_ARGS, SIM_UNIFORMS, EMITTER_STEP, GRID_FRAME, GRID_FIT,
        Const("SIM_WORKGROUP", SIM_WORKGROUP, doc="Invocations per workgroup of the simulation "
              "kernels."),
        Const("MAX_GROUPS_X", MAX_GROUPS_X, doc="Dispatches wider than this many workgroups "
              "fold into y (WebGPU's per-dimension limit)."),
        Const("MAX_SPHERES", MAX_SPHERES, doc="Most sphere obstacles."),
        Const("MAX_EMITTERS", MAX_EMITTERS, doc="Most emitters."),
        Const("LOBE_COUNT", LOBE_COUNT, doc="Bumps of an emitter's lobe field "
              "(pywgsmoke.sim.emitter.LOBE_COUNT)."),
        Const("LOBE_SHARPNESS", LOBE_SHARPNESS, "f32", doc="kappa of each bump, "
              "exp(kappa (d . a - 1)): about 35 degrees wide."),
        Const("INVALID", INVALID),
        Const("WALL_GAP", WALL_GAP, "f32", doc="m inside a wall that simulate_particle puts a "
              "particle."),
    )
