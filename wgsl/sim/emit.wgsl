// Stage 1, emit_particle: take free slots from DeadList and fill them with new particles.
// Two dispatches: emit_reserve (one invocation) takes min(requested, free) slots off the top
// of DeadList, so the counter can never underflow however many are requested (the rest is
// dropped and counted); emit_particle then writes one particle per reserved slot, from the
// report's lattice layers or from every emitter's stream (one dispatch whatever their number).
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
// This step's share of each emitter (the stream; the lattice uses u's emitter fields).
@group(0) @binding(28) var<uniform> emitters: array<EmitterStep, MAX_EMITTERS>;

@compute @workgroup_size(1)
fn emit_reserve() {
    let free = atomicLoad(&counters.dead);
    let take = min(min(u.emit_count, u.capacity), free);
    atomicStore(&counters.dead, free - take);
    atomicStore(&counters.emit_base, free - take);
    atomicStore(&counters.emit_take, take);
    atomicAdd(&counters.emitted, take);
    atomicAdd(&counters.dropped, u.emit_count - take + u.emit_cut);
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

    if (EMIT_STREAM) {
        emit_stream(slot, k);
    } else {
        emit_lattice(slot, k);
    }
}

// Four uniform random numbers in [0, 1) from the hash chain at `h`, and the chain's next link.
struct Randoms {
    r: vec4<f32>,
    next: u32,
}

fn randoms(h0: u32) -> Randoms {
    var h = h0;
    var r: vec4<f32>;
    for (var i = 0; i < 4; i++) {
        r[i] = unit(h);
        h = pcg(h);
    }
    return Randoms(r, h);
}

// Particle k of this step from the report's lattice layers: lattice point k % points of layer
// k / points of the emitter disc, jittered.
fn emit_lattice(slot: u32, k: u32) {
    // The random stream depends only on the seed and the particle's serial number.
    let rand = randoms(pcg(u.emit_serial + k + pcg(u.seed)));
    let r = rand.r;
    let lifetime = u.lifetime + (r.w * 2.0 - 1.0) * u.lifetime_jitter;
    let layer = k / u.emit_layer_points;
    let point = emit_points[k % u.emit_layer_points].xy;
    let jitter = (r.xyz * 2.0 - 1.0) * (u.emit_jitter * u.emit_spacing);
    // A layer emitted `age` seconds before the end of this step has travelled velocity * age.
    let age = max(u.emit_age0 - f32(layer) * u.emit_layer_interval, 0.0);
    let position = u.emitter_center + point.x * u.emitter_u + point.y * u.emitter_v
        + u.emitter_velocity * age + jitter;
    finish_particle(slot, position, u.emitter_velocity, lifetime, u.emit_temperature, age, 0u);
}

// Particle k of this step from the emitters' stream: its emitter's, at a point of that
// emitter's shape (uniform by area or volume), at a moment of the step (a burst's: the
// burst's), with a velocity in the emitter's cone.
fn emit_stream(slot: u32, k: u32) {
    var e = 0u;
    for (var i = 1u; i < EMITTER_COUNT; i++) {
        e = select(e, i, k >= emitters[i].first);
    }
    let em = emitters[e];
    let j = k - em.first;
    // The random stream depends only on the seed, the emitter and the particle's serial.
    let first = randoms(pcg(em.serial + j + pcg(u.seed + e * 0x9e3779b9u)));
    let second = randoms(first.next);
    let r = first.r;
    let q = second.r;
    var offset: vec3<f32>;
    if (em.shape == 0u) {  // disc: uniform by area in its plane
        let radius = em.radius * sqrt(r.x);
        let angle = 6.2831853 * r.y;
        offset = radius * (cos(angle) * em.axis_u + sin(angle) * em.axis_v);
    } else if (em.shape == 1u) {  // sphere: uniform by volume
        let z = 2.0 * r.y - 1.0;
        let angle = 6.2831853 * q.z;
        let ring = sqrt(max(1.0 - z * z, 0.0));
        offset = em.radius * pow(r.x, 1.0 / 3.0) * vec3<f32>(ring * cos(angle), z,
                                                             ring * sin(angle));
    } else {  // box
        offset = (vec3<f32>(r.x, r.y, q.z) * 2.0 - 1.0) * em.size;
    }
    let age = select(r.z * u.dt, em.burst_age, j < em.burst);
    // The moving centre where it was at the particle's moment.
    let center = mix(em.center1, em.center0, clamp(age / u.dt, 0.0, 1.0));
    let away = length(offset);
    let direction = select(vec3<f32>(0.0), offset / away, away > 0.0);
    // The lobes: hot fast bulges and cool slow ones by direction from the centre.
    var lobe = 1.0;
    if (em.lobes > 0.0) {
        lobe = max(1.0 + em.lobes * lobe_field(direction, em.lobe_seed), 0.1);
        // The source itself bulges too: a dense burst's pressure drives it apart evenly, and
        // keeps the shape it starts from rather than the speeds it is given.
        offset = offset * lobe;
    }
    let base = em.velocity + em.outward * lobe * direction;
    let speed = length(base);
    let axis = base / max(speed, 1e-30);
    // Uniform in the cone around the base direction.
    let cos_tilt = 1.0 - q.x * (1.0 - em.cos_spread);
    let sin_tilt = sqrt(max(1.0 - cos_tilt * cos_tilt, 0.0));
    let turn = 6.2831853 * q.y;
    let helper = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(axis.x) > 0.9);
    let side = normalize(cross(axis, helper));
    let up = cross(axis, side);
    let velocity = speed * (cos_tilt * axis + sin_tilt * (cos(turn) * side + sin(turn) * up));
    let lifetime = em.lifetime + (r.w * 2.0 - 1.0) * em.lifetime_jitter;
    finish_particle(slot, center + offset + velocity * age, velocity, lifetime,
                    em.temperature * lobe, age, em.material);
}

// An emitter's lobe field at unit direction d (about -1..1): LOBE_COUNT bumps
// exp(LOBE_SHARPNESS (d . a_i - 1)) of alternating sign around directions a_i drawn from
// `seed` (emitter.lobe_seed): each a_i the normalised (unit(h), unit(h'), unit(h'')) * 2 - 1
// of the hash chain from pcg(seed + i).
fn lobe_field(d: vec3<f32>, seed: u32) -> f32 {
    var sum = 0.0;
    for (var i = 0u; i < LOBE_COUNT; i++) {
        let h0 = pcg(seed + i);
        let h1 = pcg(h0);
        let h2 = pcg(h1);
        let a = normalize(vec3<f32>(unit(h0), unit(h1), unit(h2)) * 2.0 - 1.0);
        let polarity = select(1.0, -1.0, (i & 1u) == 1u);
        sum += polarity * exp(LOBE_SHARPNESS * (dot(d, a) - 1.0));
    }
    return sum;
}

// A particle emitted `age` before the step's end: it has cooled and thinned for that long.
fn finish_particle(slot: u32, position: vec3<f32>, velocity: vec3<f32>, lifetime: f32,
                   temperature0: f32, age: f32, material: u32) {
    let temperature = temperature0 * exp(-u.cooling * age);
    let smoke = exp(-u.dissipation * age);
    pool[slot] = Particle(position, 0.0, velocity, 0.0, vec3<f32>(0.0), lifetime, temperature,
                          smoke, age, material);
}
