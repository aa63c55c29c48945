// Stage 8 of the seed, simulate_particle: lifetime, buoyancy (eq. 9) and wind, Euler
// integration (eqs. 10, 11), collisions with the spheres and the box, and the copy from
// ParticlePoolSorted back to the particle's own slot in ParticlePool.
#include "common.wgsl"
#include "release.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(1) var<storage, read_write> pool: array<Particle>;
@group(0) @binding(2) var<storage, read> sorted: array<Particle>;
@group(0) @binding(5) var<storage, read> grid_values: array<u32>;
@group(0) @binding(8) var<storage, read> args: DispatchArgs;
// Sphere obstacles: centre xyz and radius w, world m.
@group(0) @binding(9) var<storage, read> spheres: array<vec4<f32>>;
// Per slot: 1 when released this step (release.wgsl).
@group(0) @binding(16) var<storage, read_write> released: array<u32>;

// Particles are put back this far (m) inside a wall, so that the next grid_particle_divide
// sees them inside the half-open domain.
const WALL_GAP: f32 = 1e-5;

// Reflect the normal velocity component when it points into the obstacle (n points out).
fn bounce(v: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let vn = dot(v, n);
    if (vn < 0.0) {
        return v - (1.0 + u.restitution) * vn * n;
    }
    return v;
}

@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle(@builtin(global_invocation_id) gid: vec3<u32>,
                     @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    var p = sorted[i];
    let slot = grid_values[i];

    p.lifetime -= u.dt;
    if (!(p.lifetime > 0.0)) {
        pool[slot] = p;
        release_slot(slot);
        return;
    }

    // Buoyancy replaces gravity: f_b = b (rho - rho0) g, upward where rho < rho0.
    let external_force = u.buoyancy * (p.density - u.rest_density) * u.gravity + u.wind;
    // Drag toward still air (SimParams.air_drag; 0 in the seed's model) as an acceleration.
    let acceleration = (p.force + external_force) / p.density - u.air_drag * p.velocity;
    p.velocity += u.dt * acceleration;
    p.position += u.dt * p.velocity;

    for (var s = 0u; s < u.sphere_count; s++) {
        let sphere = spheres[s];
        let d = p.position - sphere.xyz;
        let dist = length(d);
        if (dist < sphere.w) {
            let n = select(vec3<f32>(0.0, 1.0, 0.0), d / dist, dist > 0.0);
            p.position = sphere.xyz + n * (sphere.w + WALL_GAP);
            p.velocity = bounce(p.velocity, n);
        }
    }

    let lo = u.domain_min + vec3<f32>(WALL_GAP);
    let hi = u.domain_max - vec3<f32>(WALL_GAP);
    let open_top = (u.flags & FLAG_OPEN_TOP) != 0u;
    if (open_top && p.position.y > hi.y) {
        pool[slot] = p;
        release_slot(slot);
        return;
    }
    for (var axis = 0; axis < 3; axis++) {
        var n = vec3<f32>(0.0);
        n[axis] = 1.0;
        if (p.position[axis] < lo[axis]) {
            p.position[axis] = lo[axis];
            p.velocity = bounce(p.velocity, n);
        } else if (p.position[axis] > hi[axis]) {
            p.position[axis] = hi[axis];
            p.velocity = bounce(p.velocity, -n);
        }
    }
    pool[slot] = p;
    if (!inside_domain(p.position)) {
        // Only a position that is not a number gets here (the walls clamp the rest).
        release_slot(slot);
    }
}
