// The pair terms of the force, eqs. 5 (pressure) and 8 (viscosity), and of the heat mixing
// (docs/physics.md), shared by both SPH paths (sim/sph/force.wgsl, sim/sph/lanes/force.wgsl),
// and stage 8 once a particle's sums are complete (sim/integrate.wgsl). The including file
// declares `u` before it.
#include "sim/integrate.wgsl"

// ParticlePoolSorted as vec4: a particle's two (SortedVec4s: one load brings two fields; on
// llvmpipe every load of another invocation's data is a loop over the SIMD lanes, and the
// field-by-field loads were four), then from vec4 2 u.capacity on the particles' T', four to
// a vec4 (layout.py). Read only: the results go to ParticlePool.
@group(0) @binding(2) var<storage, read> sorted: array<vec4<f32>>;
// Below this distance (as a fraction of h) two particles count as coincident: r_ij/|r_ij| is
// undefined there, so the pair is pushed apart along x, in opposite directions for the two
// partners (momentum stays conserved).
const COINCIDENT: f32 = 1e-5;

// What the force pass reads of a particle: (position, density), (velocity, pressure) and,
// while HEAT_MIXING, its temperature excess T' (K; 0 otherwise, never loaded).
struct ForceInput {
    position: vec3<f32>,
    density: f32,
    velocity: vec3<f32>,
    pressure: f32,
    temperature: f32,
}

fn force_input(j: u32) -> ForceInput {
    let a = sorted[2u * j];
    let b = sorted[2u * j + 1u];
    var temperature = 0.0;
    if (HEAT_MIXING) {
        // One scalar load (a component of the vec4 by reference, not the whole vec4).
        temperature = sorted[2u * u.capacity + (j >> 2u)][j & 3u];
    }
    return ForceInput(a.xyz, a.w, b.xyz, b.w, temperature);
}

// The pressure, viscosity and heat terms of one pair (i, j) with r_ij < h, without the
// constant factors m, 45/(pi h^6), mu and alpha (heat_mixing), which the caller applies once.
// `heat` is ((T'_j - T'_i), 1) lap W_visc / rho_j: the sum's x is the mixing's rate, its y the
// weight that makes the step exact (finish); 0 without HEAT_MIXING.
struct PairTerms {
    pressure: vec3<f32>,
    viscosity: vec3<f32>,
    heat: vec2<f32>,
}

fn no_terms() -> PairTerms {
    return PairTerms(vec3<f32>(0.0), vec3<f32>(0.0), vec2<f32>(0.0));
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
    // eq. 8: mu m (v_j - v_i) / rho_j lap W_visc(r_ij); the heat mixing is the same sum with
    // T' for v: alpha m (T'_j - T'_i) / rho_j lap W_visc(r_ij).
    let lap = lap_visc(r, u.h, 1.0) / other.density;
    var heat = vec2<f32>(0.0);
    if (HEAT_MIXING) {
        heat = vec2<f32>(other.temperature - me.temperature, 1.0) * lap;
    }
    return PairTerms(pressure, (other.velocity - me.velocity) * lap, heat);
}

// `sums` plus `t`.
fn add_terms(sums: PairTerms, t: PairTerms) -> PairTerms {
    var out = PairTerms(sums.pressure + t.pressure, sums.viscosity + t.viscosity, sums.heat);
    if (HEAT_MIXING) {
        out.heat += t.heat;
    }
    return out;
}

// The internal force density f^p + f^v (N/m^3) from the sums of pair_terms.
fn internal_force(terms: PairTerms) -> vec3<f32> {
    return u.particle_mass
        * (u.spiky_grad * terms.pressure + (u.viscosity * u.visc_lap) * terms.viscosity);
}

// Stage 8 for sorted particle i (read as `me`) once its pair sums are complete, with the heat
// mixing's change of T' over the step (K; 0 without HEAT_MIXING). The mixing relaxes T'_i
// toward the weighted mean of its neighbours and of the ambient air T_a filling the rest of
// its kernel (weight: entrainment times heat_air_weight less the smoke's sum, where
// positive) at the rate
// k = alpha m visc_lap (sum_j lap / rho_j + air). Taken exactly over the step, the change is
// dt rate (1 - e^(-k dt)) / (k dt): the explicit step's for short steps, never past the mean
// for any step (docs/physics.md).
fn finish(i: u32, me: ForceInput, sums: PairTerms) {
    var heat_change = 0.0;
    if (HEAT_MIXING) {
        let scale = u.heat_mixing * u.particle_mass * u.visc_lap;
        let air = u.entrainment * max(u.heat_air_weight - sums.heat.y, 0.0);
        let rate = scale * (sums.heat.x + air * (ambient_temperature(me.position.y)
                                                  - me.temperature));
        let x = u.dt * scale * (sums.heat.y + air);
        // (1 - e^-x) / x, by its series where the division would lose the digits.
        let exact = select((1.0 - exp(-x)) / x, 1.0 - x * (0.5 - x / 6.0), x < 1e-3);
        heat_change = u.dt * rate * exact;
    }
    integrate(i, SortedParticle(me.position, me.density, me.velocity, me.pressure),
              internal_force(sums), heat_change);
}
