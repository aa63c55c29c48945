// Curl noise (Bridson, Hourihan & Nordenstam 2007): the air's turbulence as the curl of a
// smooth vector potential, so it is divergence-free by construction and carries the smoke in
// swirls instead of compressing it. The potential is three gradient-noise fields; it changes
// over time by blending two independent fields (seeds noise_seed0/1, weights chosen on the CPU
// so the speed stays level: pywgsmoke/sim/air.py); near the floor and the spheres it ramps to
// zero, so the flow slides along them instead of into them. Its float64 twin is
// tests/noise_reference.py. The including file declares `u` and `spheres`.

// A pseudo-random gradient in [-1, 1]^3 for a lattice point (10 bits a component).
fn lattice_gradient(cell: vec3<i32>, seed: u32) -> vec3<f32> {
    let c = bitcast<vec3<u32>>(cell);
    let h = pcg(c.x + pcg(c.y + pcg(c.z + seed)));
    let bits = vec3<u32>(h, h >> 10u, h >> 20u) & vec3<u32>(1023u);
    return vec3<f32>(bits) * (2.0 / 1023.0) - 1.0;
}

// Gradient noise at p (noise units) with quintic interpolation: (value, d value / d p). The
// gradient is the interpolant's exact derivative, which makes the curl exactly
// divergence-free (up to rounding).
fn gradient_noise(p: vec3<f32>, seed: u32) -> vec4<f32> {
    let cell = vec3<i32>(floor(p));
    let f = p - floor(p);
    let w = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    let dw = 30.0 * f * f * (f * (f - 2.0) + 1.0);
    let ga = lattice_gradient(cell, seed);
    let gb = lattice_gradient(cell + vec3<i32>(1, 0, 0), seed);
    let gc = lattice_gradient(cell + vec3<i32>(0, 1, 0), seed);
    let gd = lattice_gradient(cell + vec3<i32>(1, 1, 0), seed);
    let ge = lattice_gradient(cell + vec3<i32>(0, 0, 1), seed);
    let gf = lattice_gradient(cell + vec3<i32>(1, 0, 1), seed);
    let gg = lattice_gradient(cell + vec3<i32>(0, 1, 1), seed);
    let gh = lattice_gradient(cell + vec3<i32>(1, 1, 1), seed);
    let va = dot(ga, f);
    let vb = dot(gb, f - vec3<f32>(1.0, 0.0, 0.0));
    let vc = dot(gc, f - vec3<f32>(0.0, 1.0, 0.0));
    let vd = dot(gd, f - vec3<f32>(1.0, 1.0, 0.0));
    let ve = dot(ge, f - vec3<f32>(0.0, 0.0, 1.0));
    let vf = dot(gf, f - vec3<f32>(1.0, 0.0, 1.0));
    let vg = dot(gg, f - vec3<f32>(0.0, 1.0, 1.0));
    let vh = dot(gh, f - vec3<f32>(1.0, 1.0, 1.0));
    // The trilinear blend of the corners' values, as a polynomial in w.
    let k1 = vb - va;
    let k2 = vc - va;
    let k3 = ve - va;
    let k4 = va - vb - vc + vd;
    let k5 = va - vc - ve + vg;
    let k6 = va - vb - ve + vf;
    let k7 = -va + vb + vc - vd + ve - vf - vg + vh;
    let value = va + k1 * w.x + k2 * w.y + k3 * w.z + k4 * w.x * w.y + k5 * w.y * w.z
        + k6 * w.z * w.x + k7 * w.x * w.y * w.z;
    let gradient = ga + (gb - ga) * w.x + (gc - ga) * w.y + (ge - ga) * w.z
        + (ga - gb - gc + gd) * (w.x * w.y) + (ga - gc - ge + gg) * (w.y * w.z)
        + (ga - gb - ge + gf) * (w.z * w.x)
        + (-ga + gb + gc - gd + ge - gf - gg + gh) * (w.x * w.y * w.z)
        + dw * vec3<f32>(k1 + k4 * w.y + k6 * w.z + k7 * w.y * w.z,
                         k2 + k5 * w.z + k4 * w.x + k7 * w.z * w.x,
                         k3 + k6 * w.x + k5 * w.y + k7 * w.x * w.y);
    return vec4<f32>(value, gradient);
}

// Seeds of the potential's three components from a field's seed.
const NOISE_COMPONENT_SEEDS = vec3<u32>(0u, 0x9e3779b9u, 0x3c6ef372u);

// Bridson's ramp of the distance d to the nearest obstacle, in eddy sizes: 0 at the surface,
// 1 from one eddy away; (ramp, d ramp / d distance-in-eddies).
fn obstacle_ramp(s: f32) -> vec2<f32> {
    let t = clamp(s, 0.0, 1.0);
    let t2 = t * t;
    let ramp = t * (1.875 + t2 * (-1.25 + 0.375 * t2));
    let slope = select(0.0, 1.875 * (1.0 - t2) * (1.0 - t2), s > 0.0 && s < 1.0);
    return vec2<f32>(ramp, slope);
}

// The air's turbulent velocity at world point x, m/s.
fn turbulence_at(x: vec3<f32>) -> vec3<f32> {
    let p = x * u.noise_frequency;
    var psi = vec3<f32>(0.0);
    var d1 = vec3<f32>(0.0);  // the gradients of the potential's components (noise units)
    var d2 = vec3<f32>(0.0);
    var d3 = vec3<f32>(0.0);
    for (var k = 0u; k < 2u; k++) {
        let seed = select(u.noise_seed0, u.noise_seed1, k == 1u);
        let weight = select(u.noise_weight0, u.noise_weight1, k == 1u);
        let n1 = gradient_noise(p, seed + NOISE_COMPONENT_SEEDS.x);
        let n2 = gradient_noise(p, seed + NOISE_COMPONENT_SEEDS.y);
        let n3 = gradient_noise(p, seed + NOISE_COMPONENT_SEEDS.z);
        psi += weight * vec3<f32>(n1.x, n2.x, n3.x);
        d1 += weight * n1.yzw;
        d2 += weight * n2.yzw;
        d3 += weight * n3.yzw;
    }
    // The nearest obstacle: the floor or a sphere's surface, and the direction away from it.
    var distance = x.y - u.box_min.y;
    var away = vec3<f32>(0.0, 1.0, 0.0);
    for (var s = 0u; s < SPHERE_COUNT; s++) {
        let d = x - spheres[s].center;
        let r = length(d);
        let gap = r - spheres[s].radius;
        if (gap < distance) {
            distance = gap;
            away = select(vec3<f32>(0.0, 1.0, 0.0), d / r, r > 0.0);
        }
    }
    let ramp = obstacle_ramp(distance * u.noise_frequency);
    // curl (ramp psi) = ramp curl psi + grad ramp x psi (gradients in noise units).
    let curl = vec3<f32>(d3.y - d2.z, d1.z - d3.x, d2.x - d1.y);
    return u.turbulence * (ramp.x * curl + cross(ramp.y * away, psi));
}
