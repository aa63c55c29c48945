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

    let layer = k / u.emit_layer_points;
    let point = emit_points[k % u.emit_layer_points].xy;
    // The random stream depends only on the seed and the particle's serial number.
    var h = pcg(u.emit_serial + k + pcg(u.seed));
    let r0 = unit(h);
    h = pcg(h);
    let r1 = unit(h);
    h = pcg(h);
    let r2 = unit(h);
    h = pcg(h);
    let r3 = unit(h);
    let jitter = (vec3<f32>(r0, r1, r2) * 2.0 - 1.0) * (u.emit_jitter * u.emit_spacing);

    // A layer emitted `age` seconds before the end of this step has travelled velocity * age.
    let age = max(u.emit_age0 - f32(layer) * u.emit_layer_interval, 0.0);
    let position = u.emitter_center + point.x * u.emitter_u + point.y * u.emitter_v
        + u.emitter_velocity * age + jitter;
    let lifetime = u.lifetime + (r3 * 2.0 - 1.0) * u.lifetime_jitter;

    pool[slot] = Particle(position, 0.0, u.emitter_velocity, 0.0, vec3<f32>(0.0), lifetime,
                          0.0, 1.0, age, 0u);
}
