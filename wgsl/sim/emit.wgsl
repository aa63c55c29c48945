// Stage 1, emit_particle: take free slots from DeadList and fill them with new particles.
// Two dispatches: emit_reserve (one invocation) takes min(requested, free) slots off the top
// of DeadList, so the counter can never underflow however many are requested; emit_particle
// then writes one particle per reserved slot.
#include "sim/common.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(1) var<storage, read_write> pool: array<Particle>;
@group(0) @binding(3) var<storage, read_write> dead_list: array<u32>;
@group(0) @binding(7) var<storage, read_write> counters: Counters;
// Lattice points of one layer in the emitter disc's plane: (u, v, 0, 0), m.
@group(0) @binding(10) var<storage, read> emit_points: array<vec4<f32>>;
// The dispatch over the slots in use, [0, Counters.high_water), one invocation a slot (the
// grid build's divide and scatter).
@group(0) @binding(16) var<storage, read_write> pool_args: DispatchArgs;

@compute @workgroup_size(1)
fn emit_reserve() {
    let free = atomicLoad(&counters.dead);
    let take = min(min(u.emit_count, u.capacity), free);
    atomicStore(&counters.dead, free - take);
    atomicStore(&counters.emit_base, free - take);
    atomicStore(&counters.emit_take, take);
    atomicAdd(&counters.emitted, take);
    // DeadList hands out released slots before fresh ones, and fresh ones from the lowest up
    // (Simulation._write_state): every slot handed out is below capacity - the lowest count of
    // free slots so far. The passes over the pool need cover only those.
    let high = max(atomicLoad(&counters.high_water), u.capacity - (free - take));
    atomicStore(&counters.high_water, high);
    pool_args = dispatch_over(high);
}

@compute @workgroup_size(SIM_WORKGROUP)
fn emit_particle(@builtin(global_invocation_id) gid: vec3<u32>,
                 @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = linear_index(gid, nwg);
    let take = atomicLoad(&counters.emit_take);
    if (k >= take) {
        return;
    }
    // DeadList is a stack: the reserved slots are [emit_base, emit_base + take); handing out
    // the top one first gives a fresh pool the slots 0, 1, 2, ... in order.
    let slot = dead_list[atomicLoad(&counters.emit_base) + take - 1u - k];

    // The random stream depends only on the seed and the particle's serial number.
    var h = pcg(u.emit_serial + k + pcg(u.seed));
    let r0 = unit(h);
    h = pcg(h);
    let r1 = unit(h);
    h = pcg(h);
    let r2 = unit(h);
    h = pcg(h);
    let r3 = unit(h);
    let lifetime = u.lifetime + (r3 * 2.0 - 1.0) * u.lifetime_jitter;

    var position: vec3<f32>;
    var velocity = u.emitter_velocity;
    var age: f32;
    if (EMIT_STREAM) {
        // A continuous stream: a point of the disc uniform by area, a moment of the step
        // (emitted `age` before its end), a direction uniform in the cone around the
        // emitter's axis; on average as many particles a second as the lattice's layers.
        h = pcg(h);
        let r4 = unit(h);
        h = pcg(h);
        let r5 = unit(h);
        let radius = u.emitter_radius * sqrt(r0);
        let angle = 6.2831853 * r1;
        age = r2 * u.dt;
        let cos_tilt = 1.0 - r4 * (1.0 - u.emit_cos_spread);
        let sin_tilt = sqrt(max(1.0 - cos_tilt * cos_tilt, 0.0));
        let turn = 6.2831853 * r5;
        let speed = length(u.emitter_velocity);
        let axis = u.emitter_velocity / max(speed, 1e-30);
        velocity = speed * (cos_tilt * axis
            + sin_tilt * (cos(turn) * u.emitter_u + sin(turn) * u.emitter_v));
        position = u.emitter_center + radius * (cos(angle) * u.emitter_u
            + sin(angle) * u.emitter_v) + velocity * age;
    } else {
        // The seed's layers: lattice point k % points of layer k / points, jittered.
        let layer = k / u.emit_layer_points;
        let point = emit_points[k % u.emit_layer_points].xy;
        let jitter = (vec3<f32>(r0, r1, r2) * 2.0 - 1.0) * (u.emit_jitter * u.emit_spacing);
        // A layer emitted `age` seconds before the end of this step has travelled
        // velocity * age.
        age = max(u.emit_age0 - f32(layer) * u.emit_layer_interval, 0.0);
        position = u.emitter_center + point.x * u.emitter_u + point.y * u.emitter_v
            + u.emitter_velocity * age + jitter;
    }
    // Emitted `age` before the step's end: it has cooled and thinned for that long already.
    let temperature = u.emit_temperature * exp(-u.cooling * age);
    let smoke = exp(-u.dissipation * age);
    pool[slot] = Particle(position, 0.0, velocity, 0.0, vec3<f32>(0.0), lifetime, temperature,
                          smoke, age, 0u);
}
