// Stage 8 of the seed, simulate_particle, for one particle of ParticlePoolSorted: lifetime,
// buoyancy (eq. 9) and wind, Euler integration (eqs. 10, 11), collisions with the spheres and
// the box, and the copy back to the particle's own slot in ParticlePool; beyond the report's
// model, the heat's buoyancy and cooling, the drag toward the air's velocity (wind, gusts,
// turbulence) and the smoke's dissipation (docs/physics.md). The force passes (sim/sph) call
// it as soon as a particle's force is summed: a pass of its own loaded the particle a second
// time and stored the force only to load it again. The including file declares `u`.
#include "sim/common.wgsl"
#include "sim/release.wgsl"

// ParticlePool as four vec4 a slot (position|density, velocity|pressure, force|lifetime,
// temperature|smoke|age|material; tests/test_layout.py checks the layout): four stores
// instead of one per field.
@group(0) @binding(1) var<storage, read_write> pool: array<vec4<f32>>;
// The GridList values: the ParticlePool slot of each sorted particle.
@group(0) @binding(5) var<storage, read> grid_values: array<u32>;
// Sphere obstacles; the first SPHERE_COUNT are in use.
@group(0) @binding(9) var<uniform> spheres: array<Sphere, MAX_SPHERES>;
// A bit per slot: set when released this step (release.wgsl).
@group(0) @binding(15) var<storage, read_write> released: array<atomic<u32>>;

#include "sim/noise.wgsl"

// The air a fan blows at world point x (m/s): a jet along fan_velocity from fan_position, of
// Gaussian profile fan_radius across, fading in over its first tenth and out over its last
// two fifths of fan_length (Simulation.set_fan; zero when there is none).
fn fan_at(x: vec3<f32>) -> vec3<f32> {
    let speed = length(u.fan_velocity);
    let axis = u.fan_velocity / max(speed, 1e-30);
    let d = x - u.fan_position;
    let along = dot(d, axis);
    let across2 = max(dot(d, d) - along * along, 0.0);
    let far = u.fan_length;
    let reach = smoothstep(-0.1 * far, 0.0, along) * (1.0 - smoothstep(0.6 * far, far, along));
    let r2 = max(u.fan_radius * u.fan_radius, 1e-12);
    return select(vec3<f32>(0.0), u.fan_velocity * (reach * exp(-across2 / r2)), speed > 0.0);
}

// The ambient air's temperature excess over the ground air at world height y (K): 0 below
// inversion_height, warming by inversion_lapse per metre above it (docs/physics.md).
fn ambient_temperature(y: f32) -> f32 {
    return u.inversion_lapse * max(y - u.inversion_height, 0.0);
}

// Reflect the normal velocity component when it points into the obstacle (n points out).
fn bounce(v: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let vn = dot(v, n);
    if (vn < 0.0) {
        return v - (1.0 + u.restitution) * vn * n;
    }
    return v;
}

// Sorted particle i (`p`) with the force just summed for it (N/m^3) and the heat mixing's
// change of T' over the step (K; 0 without HEAT_MIXING), integrated over u.dt and written to
// its slot, with the lifetime it started the step with there less u.dt. One exit for every
// path.
fn integrate(i: u32, p: SortedParticle, force: vec3<f32>, heat_change: f32) {
    var position = p.position;
    let density = p.density;
    var velocity = p.velocity;
    let slot = grid_values[i];
    let lifetime = pool[4u * slot + 2u].w - u.dt;
    let state = pool[4u * slot + 3u];
    // The heat mixing with the neighbours, then Newton's cooling toward the ambient air where
    // the particle is (smoke that has levelled out in a warm layer stays neutral there instead
    // of sinking back), and the smoke's thinning, each exactly over the step
    // (docs/physics.md).
    var temperature = state.x;
    if (HEAT_MIXING) {
        temperature += heat_change;
    }
    let ambient = ambient_temperature(position.y);
    temperature = ambient + (temperature - ambient) * u.cooling_factor;
    let smoke = state.y * u.smoke_factor;
    let age = state.z + u.dt;

    var gone = !(lifetime > 0.0);
    if (!gone) {
        // Buoyancy replaces gravity: f_b = b (rho - rho0) g, upward where rho < rho0.
        let external_force = u.buoyancy * (density - u.rest_density) * u.gravity + u.wind;
        // The air the smoke moves in: wind and gusts, and its turbulence where there is any.
        var air = u.air_velocity + fan_at(position);
        if (TURBULENCE) {
            air += turbulence_at(position);
        }
        // Drag toward the air (SimParams.air_drag; 0 in the report's model) as an acceleration.
        var acceleration = (force + external_force) / density + u.air_drag * (air - velocity);
        // Boussinesq: smoke warmer than the air around it is lighter by thermal_expansion
        // (T' - T_a).
        acceleration -= u.gravity * (u.thermal_expansion * (state.x - ambient));
        velocity += u.dt * acceleration;
        position += u.dt * velocity;

        for (var s = 0u; s < SPHERE_COUNT; s++) {
            let sphere = spheres[s];
            let d = position - sphere.center;
            let dist = length(d);
            if (dist < sphere.radius) {
                let n = select(vec3<f32>(0.0, 1.0, 0.0), d / dist, dist > 0.0);
                position = sphere.center + n * (sphere.radius + WALL_GAP);
                // The bounce is relative to the sphere: a moving sphere pushes the smoke.
                velocity = sphere.velocity + bounce(velocity - sphere.velocity, n);
            }
        }

        // The walls, all three axes at once: bounce() against an axis normal changes only
        // that component, to v - (1 + restitution) v when v points into the wall. A face
        // that is no wall lets the smoke through (WALLS).
        let lo = u.box_min + vec3<f32>(WALL_GAP);
        let hi = u.box_max - vec3<f32>(WALL_GAP);
        let bits = vec3<u32>(WALLS) >> vec3<u32>(0u, 2u, 4u);
        let low_wall = (bits & vec3<u32>(1u)) != vec3<u32>(0u);
        let high_wall = (bits & vec3<u32>(2u)) != vec3<u32>(0u);
        let below = (position < lo) & low_wall;
        let above = (position > hi) & high_wall & !below;
        position = select(select(position, hi, above), lo, below);
        let zero = vec3<f32>(0.0);
        let into = (below & (velocity < zero)) | (above & (velocity > zero));
        velocity = select(velocity, velocity - (1.0 + u.restitution) * velocity, into);
        // Released: beyond the release region (or not a number), or thinned to nothing.
        gone = !inside_domain(position) || smoke < u.smoke_release;
    }
    if (gone) {
        release_slot(slot);
    }
    pool[4u * slot] = vec4<f32>(position, density);
    pool[4u * slot + 1u] = vec4<f32>(velocity, p.pressure);
    pool[4u * slot + 2u] = vec4<f32>(force, select(lifetime, 0.0, gone));
    pool[4u * slot + 3u] = vec4<f32>(temperature, smoke, age, state.w);
}
