// The pair terms of the force, eqs. 5 (pressure) and 8 (viscosity), shared by both SPH paths
// (sim/sph/force.wgsl, sim/sph/lanes/force.wgsl), and stage 8 once a particle's sums are
// complete (sim/integrate.wgsl). The including file declares `u` before it.
#include "sim/integrate.wgsl"

// ParticlePoolSorted in particle.wgsl's vec4 view: one load brings two fields (on llvmpipe
// every load of another invocation's data is a loop over the SIMD lanes, and the
// field-by-field loads were four). Read only: the results go to ParticlePool.
@group(0) @binding(2) var<storage, read> sorted: array<SortedVec4s>;
// Below this distance (as a fraction of h) two particles count as coincident: r_ij/|r_ij| is
// undefined there, so the pair is pushed apart along x, in opposite directions for the two
// partners (momentum stays conserved).
const COINCIDENT: f32 = 1e-5;

// What the force pass reads of a particle: (position, density) and (velocity, pressure).
struct ForceInput {
    position: vec3<f32>,
    density: f32,
    velocity: vec3<f32>,
    pressure: f32,
}

fn force_input(j: u32) -> ForceInput {
    let a = sorted[j].position_density;
    let b = sorted[j].velocity_pressure;
    return ForceInput(a.xyz, a.w, b.xyz, b.w);
}

// The pressure and viscosity terms of one pair (i, j) with r_ij < h, without the constant
// factors m, 45/(pi h^6) and mu, which the caller applies once.
struct PairTerms {
    pressure: vec3<f32>,
    viscosity: vec3<f32>,
}

fn pair_terms(i: u32, me: ForceInput, j: u32, other: ForceInput, d: vec3<f32>,
              r2: f32) -> PairTerms {
    var r = sqrt(r2);
    var dir = vec3<f32>(select(-1.0, 1.0, i < j), 0.0, 0.0);
    if (r > COINCIDENT * u.h) {
        dir = d / r;
    } else {
        r = 0.0;
    }
    // eq. 5: -m (p_i + p_j) / (2 rho_j) grad W_spiky(r_ij)
    let pressure = -((me.pressure + other.pressure) / (2.0 * other.density))
        * grad_spiky(dir, r, u.h, 1.0);
    // eq. 8: mu m (v_j - v_i) / rho_j lap W_visc(r_ij)
    let viscosity = (other.velocity - me.velocity) * (lap_visc(r, u.h, 1.0) / other.density);
    return PairTerms(pressure, viscosity);
}

// The internal force density f^p + f^v (N/m^3) from the sums of pair_terms.
fn internal_force(terms: PairTerms) -> vec3<f32> {
    return u.particle_mass
        * (u.spiky_grad * terms.pressure + (u.viscosity * u.visc_lap) * terms.viscosity);
}

// Stage 8 for sorted particle i (read as `me`) once its pair sums are complete.
fn finish(i: u32, me: ForceInput, sums: PairTerms) {
    integrate(i, SortedParticle(me.position, me.density, me.velocity, me.pressure),
              internal_force(sums));
}
