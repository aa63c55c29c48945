// Shared by every simulation stage: the particle record, the counters, the uniform block and
// the SPH kernels of Müller et al. 2003. Each struct here has a numpy twin in
// pywgsmoke/layout.py; tests/test_layout.py checks their sizes and offsets against each other.

#include "sim/particle.wgsl"

// The simulation's atomic counters (the seed's DeadList and GridList counters; the SortList
// and its counter belong to the renderer), in one buffer so a single binding serves every
// stage.
struct Counters {
    dead: atomic<u32>,        // DeadList[0, dead) holds the free slots
    grid: atomic<u32>,        // GridList entries written this frame
    emit_take: atomic<u32>,   // slots reserved for emission this frame
    emit_base: atomic<u32>,   // DeadList index of the first reserved slot
    emitted: atomic<u32>,     // particles emitted since the last reset
    killed: atomic<u32>,      // particles returned to DeadList since the last reset
    high_water: atomic<u32>,  // slots [0, high_water) are all ever handed out since the reset
    dropped: atomic<u32>,     // particles not emitted for want of free slots, since the reset
    // The lists of this step (zeroed together at its start):
    groups: atomic<u32>,      // density groups of more than GROUP_SIZE (order_copy.wgsl)
    dense_groups: atomic<u32>,  // groups whose list did not fit (lanes/density.wgsl)
    wide_groups: atomic<u32>, // wide density groups (order_copy.wgsl)
    four_groups: atomic<u32>, // density groups of at most GROUP_SIZE (order_copy.wgsl)
}

// A sphere obstacle: centre (world m), radius (m) and velocity (m/s; a sphere moved by the
// application pushes the smoke it meets).
struct Sphere {
    center: vec3<f32>,
    radius: f32,
    velocity: vec3<f32>,
    _pad: f32,
}

// Indirect dispatch arguments over the particles inside the grid, written on the GPU after
// grid_particle_divide. A buffer of its own: a pass may use a buffer as INDIRECT only where
// it is bound read-only, and the counters are written by the passes that read these.
struct DispatchArgs {
    x: u32,      // workgroups
    y: u32,
    z: u32,
    count: u32,  // particles inside the grid (a copy of Counters.grid)
}

struct SimUniforms {
    domain_min: vec3<f32>,      // grid / domain lower corner, world m
    cell_size: f32,             // grid cell edge, m (= h / cell_reach)
    domain_max: vec3<f32>,      // upper corner, world m
    particle_mass: f32,         // kg
    grid_dims: vec3<u32>,       // cells per axis
    num_cells: u32,
    gravity: vec3<f32>,         // m/s^2
    dt: f32,                    // s
    wind: vec3<f32>,            // external force density, N/m^3
    rest_density: f32,          // kg/m^3
    stiffness: f32,             // J (k of eq. 6)
    viscosity: f32,             // Pa s (mu of eq. 8)
    buoyancy: f32,              // b of eq. 9, dimensionless
    restitution: f32,           // collision velocity kept along the normal, 0..1
    h: f32,                     // smoothing radius, m
    h2: f32,
    poly6: f32,                 // 315 / (64 pi h^9)
    spiky_grad: f32,            // 45 / (pi h^6)
    visc_lap: f32,              // 45 / (pi h^6)
    capacity: u32,              // ParticlePool length
    _pad6: u32,                 // (the sphere count and the switches are pipeline constants)
    _pad7: u32,
    emitter_center: vec3<f32>,  // world m
    emitter_radius: f32,        // m
    emitter_velocity: vec3<f32>,// m/s
    emit_jitter: f32,           // position jitter, fraction of the lattice spacing
    emitter_u: vec3<f32>,       // unit vectors spanning the emitter disc
    lifetime: f32,              // s
    emitter_v: vec3<f32>,
    lifetime_jitter: f32,       // s, uniform +-
    emit_count: u32,            // particles requested this frame
    emit_serial: u32,           // particles requested before this frame (random stream id)
    seed: u32,
    emit_layer_points: u32,     // lattice points in one emitted layer
    emit_age0: f32,             // age at the end of this step of the frame's first layer, s
    emit_layer_interval: f32,   // s between layers
    emit_spacing: f32,          // lattice spacing of emitted particles, m
    cell_reach: u32,            // cells per h: a neighbour is at most this many cells away
    air_drag: f32,              // 1/s: drag toward the air, a = air_drag (v_air - v) (0: none)
    emit_temperature: f32,      // K above ambient, of emitted smoke
    emit_cos_spread: f32,       // cosine of the emitted velocities' cone half-angle (stream)
    thermal_expansion: f32,     // 1/K: Boussinesq buoyancy a = -g thermal_expansion T'
    air_velocity: vec3<f32>,    // m/s: the wind and this step's gust
    turbulence: f32,            // m/s: the curl noise's speed scale
    noise_frequency: f32,       // 1/m: 1 / the eddies' size
    noise_weight0: f32,         // weights of the two noise fields blended at this step
    noise_weight1: f32,
    noise_seed0: u32,           // seeds of those two fields (sim/noise.wgsl)
    noise_seed1: u32,
    cooling_factor: f32,        // exp(-cooling dt): a step's cooling of T'
    smoke_factor: f32,          // exp(-dissipation dt): a step's thinning of the smoke
    cooling: f32,               // 1/s (emission: smoke cools from its moment of emission on)
    dissipation: f32,           // 1/s (emission: smoke thins from its moment of emission on)
    fan_radius: f32,            // m: the fan's jet's radius (Simulation.set_fan)
    fan_length: f32,            // m: how far it blows
    emit_cut: u32,              // particles this step's emitters wanted beyond the pool's size
    fan_position: vec3<f32>,    // world m: where it blows from
    _pad4: f32,
    fan_velocity: vec3<f32>,    // m/s: the air's velocity on its axis (0: no fan)
    _pad5: f32,
}

// Per-simulation switches, fixed when pywgsmoke/sim/simulation.py makes the pipelines (it remakes them
// when the parameters change). As pipeline constants they cost nothing at run time; read from
// the uniform buffer, a branch on them made lavapipe (Mesa 22) recompile the shader with the
// value inlined each time the pipeline was bound: 0.7-2 ms a dispatch for the big passes.
override OPEN_TOP: bool = false;        // the box has no lid: particles above domain_max.y die
override CLAMP_PRESSURE: bool = true;   // p = max(k (rho - rho0), 0)
override NEIGHBOUR_LIST: bool = true;   // the density pass lists neighbours for the force pass
override SPHERE_COUNT: u32 = 0u;        // sphere obstacles in use (at most MAX_SPHERES)
// Cells of at least this many particles are searched in wide groups of 2 GROUP_SIZE
// (sim/sph/lanes/density.wgsl): that dense, their lists would not fit. (SimParams.wide_cell; a test
// turns it off to compare.)
override WIDE_CELL: u32 = 10u;
// The density pipeline for groups of at most GROUP_SIZE particles (lanes/density.wgsl): one vec4
// of lanes, the second vec4's arithmetic and list stores compiled out.
override FOUR_LANES: bool = false;
// The extensions beyond the seed's model that cost work per particle (SimParams): the air's
// turbulence, the emitter's continuous stream.
override TURBULENCE: bool = false;
override EMIT_STREAM: bool = false;
// Emitters in use (SimParams.emitter_list; at most MAX_EMITTERS, pywgsmoke.sim.params).
override EMITTER_COUNT: u32 = 1u;
const MAX_EMITTERS: u32 = 16u;
// grid_order_copy lists the density groups of the lane path (sim/sph/lanes); the plain path
// has none.
override DENSITY_GROUPS: bool = true;

const INVALID: u32 = 0xffffffffu;

// Most sphere obstacles (pywgsmoke.sim.params.MAX_SPHERES).
const MAX_SPHERES: u32 = 16u;

// Particles of one cell that the density pass handles together, one per vec4 lane
// (pywgsmoke.sim.layout.GROUP_SIZE; lanes/force.wgsl explains why).
const GROUP_SIZE: u32 = 4u;

// Invocations per workgroup of the simulation kernels (pywgsmoke.sim.layout.SIM_WORKGROUP).
const SIM_WORKGROUP: u32 = 64u;
// Dispatches wider than 65535 workgroups fold into y (WebGPU's per-dimension limit).
const MAX_GROUPS_X: u32 = 65535u;

// The indirect dispatch over n invocations (folded into y past MAX_GROUPS_X workgroups).
fn dispatch_over(n: u32) -> DispatchArgs {
    let wgs = (n + SIM_WORKGROUP - 1u) / SIM_WORKGROUP;
    let x = min(wgs, MAX_GROUPS_X);
    let y = select(1u, (wgs + MAX_GROUPS_X - 1u) / MAX_GROUPS_X, wgs > 0u);
    return DispatchArgs(x, select(0u, y, wgs > 0u), 1u, n);
}

// PCG hash (Jarzynski & Olano 2020): a good 32-bit mix, cheap on every GPU.
fn pcg(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Uniform in [0, 1) from 24 random bits.
fn unit(bits: u32) -> f32 {
    return f32(bits >> 8u) * (1.0 / 16777216.0);
}

fn linear_index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * SIM_WORKGROUP;
}

// Kernels in 3D (Müller et al. 2003), zero outside the support h. Pure functions of their
// arguments; `coef` is the normalisation precomputed on the CPU in float64.
fn w_poly6(r2: f32, h2: f32, coef: f32) -> f32 {
    let d = max(h2 - r2, 0.0);
    return coef * d * d * d;            // coef = 315 / (64 pi h^9)
}

// grad W_spiky at r_ij = r * dir (dir a unit vector): -45/(pi h^6) (h - r)^2 dir.
fn grad_spiky(dir: vec3<f32>, r: f32, h: f32, coef: f32) -> vec3<f32> {
    let d = max(h - r, 0.0);
    return -coef * d * d * dir;         // coef = 45 / (pi h^6)
}

fn lap_visc(r: f32, h: f32, coef: f32) -> f32 {
    return coef * max(h - r, 0.0);      // coef = 45 / (pi h^6)
}

// The pressure of eq. 6 from a density (kg/m^3), in Pa: k (rho - rho0), clamped at 0 when
// CLAMP_PRESSURE is set (docs/physics.md). Reads the module's `u` like the helpers below.
fn pressure_of(rho: f32) -> f32 {
    let p = u.stiffness * (rho - u.rest_density);
    return select(p, max(p, 0.0), CLAMP_PRESSURE);
}

// The grid helpers below read the module's `u: SimUniforms`, which every simulation shader
// declares at @group(0) @binding(0).

// Inside the grid's half-open box [domain_min, domain_max)? False for NaN positions.
fn inside_domain(p: vec3<f32>) -> bool {
    return all(p >= u.domain_min) && all(p < u.domain_max);
}

// Integer cell coordinates of a position inside the domain, clamped against rounding at the
// upper faces.
fn cell_coords(p: vec3<f32>) -> vec3<i32> {
    let c = vec3<i32>(floor((p - u.domain_min) / u.cell_size));
    return clamp(c, vec3<i32>(0), vec3<i32>(u.grid_dims) - vec3<i32>(1));
}

fn cell_index(c: vec3<i32>) -> u32 {
    let d = u.grid_dims;
    return u32(c.x) + d.x * (u32(c.y) + d.y * u32(c.z));
}
