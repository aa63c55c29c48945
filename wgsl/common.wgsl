// Shared by every simulation stage: the particle record, the counters, the uniform block and
// the SPH kernels of Müller et al. 2003. Each struct here has a numpy twin in
// pywgsmoke/layout.py; tests/test_layout.py checks their sizes and offsets against each other.

// ParticlePool / ParticlePoolSorted entry: 12 floats, scalars packed into the vec3 padding.
struct Particle {
    position: vec3<f32>,   // world space, m
    density: f32,          // kg/m^3 (eq. 2, self term included)
    velocity: vec3<f32>,   // m/s
    pressure: f32,         // Pa (eq. 6)
    force: vec3<f32>,      // internal force density f^p + f^v, N/m^3 (eqs. 5, 8)
    lifetime: f32,         // remaining life, s; <= 0 marks a free slot
}

// The atomic counters of the seed (DeadList, GridList, SortList) and the indirect dispatch
// arguments derived from them, in one buffer so a single binding serves every stage.
struct Counters {
    dead: atomic<u32>,        // DeadList[0, dead) holds the free slots
    grid: atomic<u32>,        // GridList entries written this frame
    sort: atomic<u32>,        // SortList entries (particles to draw)
    emit_take: atomic<u32>,   // slots reserved for emission this frame
    emit_base: atomic<u32>,   // DeadList index of the first reserved slot
    emitted: atomic<u32>,     // particles emitted since the last reset
    killed: atomic<u32>,      // particles returned to DeadList since the last reset
    _pad0: u32,
    grid_dispatch: vec4<u32>, // workgroups (x, y, z) over the grid count, w unused
}

struct SimUniforms {
    domain_min: vec3<f32>,      // grid / domain lower corner, world m
    cell_size: f32,             // grid cell edge, m (= h)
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
    sphere_count: u32,
    flags: u32,                 // FLAG_* below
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
    _pad1: f32,
    _pad2: f32,
}

const FLAG_OPEN_TOP: u32 = 1u;        // the box has no lid: particles above domain_max.y die
const FLAG_CLAMP_PRESSURE: u32 = 2u;  // p = max(k (rho - rho0), 0)

const INVALID: u32 = 0xffffffffu;

// Kernels in 3D. r2 = |r|^2; zero outside the support.
fn w_poly6(r2: f32, u: SimUniforms) -> f32 {
    let d = max(u.h2 - r2, 0.0);
    return u.poly6 * d * d * d;
}

// grad W_spiky: -45/(pi h^6) (h - r)^2 r/|r|. Coincident particles have no direction: the
// caller passes r > 0 (see guard_direction).
fn grad_spiky(rij: vec3<f32>, r: f32, u: SimUniforms) -> vec3<f32> {
    let d = max(u.h - r, 0.0);
    return -u.spiky_grad * d * d * (rij / r);
}

fn lap_visc(r: f32, u: SimUniforms) -> f32 {
    return u.visc_lap * max(u.h - r, 0.0);
}

// Integer cell coordinates of a world position (may lie outside the grid).
fn cell_coords(p: vec3<f32>, u: SimUniforms) -> vec3<i32> {
    return vec3<i32>(floor((p - u.domain_min) / u.cell_size));
}

fn cell_inside(c: vec3<i32>, u: SimUniforms) -> bool {
    return all(c >= vec3<i32>(0)) && all(c < vec3<i32>(u.grid_dims));
}

fn cell_index(c: vec3<i32>, u: SimUniforms) -> u32 {
    let d = u.grid_dims;
    return u32(c.x) + d.x * (u32(c.y) + d.y * u32(c.z));
}
