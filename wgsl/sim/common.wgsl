// Shared by every simulation stage: the particle records, the counters, the uniform block,
// the switches and the SPH kernels of Müller et al. 2003. The structs and consts are declared
// in pywgsmoke/sim/layout.py (gen/: made from those declarations).

#include "sim/particle.wgsl"
#include "gen/sim_layout.wgsl"

// Per-simulation switches, fixed when pywgsmoke/sim/simulation.py makes the pipelines (it remakes them
// when the parameters change). As pipeline constants they cost nothing at run time; read from
// the uniform buffer, a branch on them made lavapipe (Mesa 22) recompile the shader with the
// value inlined each time the pipeline was bound: 0.7-2 ms a dispatch for the big passes.
// The box's faces that are walls, a bit each (SimParams.wall_mask: -x, +x, floor, ceiling,
// back, front); smoke leaves through the others and is released beyond the release region.
override WALLS: u32 = 63u;
override CLAMP_PRESSURE: bool = true;   // p = max(k (rho - rho0), 0)
override SPHERE_COUNT: u32 = 0u;        // sphere obstacles in use (at most MAX_SPHERES)
// The extensions beyond the report's model that cost work per particle (SimParams): the air's
// turbulence, the emitter's continuous stream, the heat mixing between neighbours (a load per
// neighbour in the force pass).
override TURBULENCE: bool = false;
override EMIT_STREAM: bool = false;
override HEAT_MIXING: bool = false;
// Emitters in use (SimParams.emitter_list; at most MAX_EMITTERS, pywgsmoke.sim.params).
override EMITTER_COUNT: u32 = 1u;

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

// Inside the release region's half-open box [release_min, release_max)? False for NaN
// positions. The grid is fitted to the particles inside it each step (sim/grid/bounds.wgsl).
fn inside_domain(p: vec3<f32>) -> bool {
    return all(p >= u.release_min) && all(p < u.release_max);
}

// Cell coordinates of a position on the lattice of cell_size from grid_origin, not offset
// by the fitted grid's first cell. The offset is subtracted in integers: the same cell as a
// grid over the whole box gives, to the bit.
fn lattice_cell(p: vec3<f32>) -> vec3<i32> {
    return vec3<i32>(floor((p - u.grid_origin) / u.cell_size));
}

// Integer cell coordinates in the fitted grid of a position inside it, clamped against
// rounding at its faces.
fn cell_coords(p: vec3<f32>) -> vec3<i32> {
    let c = lattice_cell(p) - u.grid_lo;
    return clamp(c, vec3<i32>(0), vec3<i32>(u.grid_dims) - vec3<i32>(1));
}

fn cell_index(c: vec3<i32>) -> u32 {
    let d = u.grid_dims;
    return u32(c.x) + d.x * (u32(c.y) + d.y * u32(c.z));
}
