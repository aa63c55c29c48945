// Stages 7 and 8 of the report over ParticlePoolSorted (grid order), in one pass: the force
// (simulate_particle_force, eqs. 5 and 8) and the heat mixing over the neighbour list of the density pass
// (lanes/density.wgsl, which also does stage 6, the pressure) or, where it did not fit, the grid
// search; then, as soon as a particle's force is summed, its integration and the copy back to
// ParticlePool (simulate_particle, integrate.wgsl).
#include "sim/sph/lanes/search.wgsl"
#include "sim/sph/pairs.wgsl"

@group(0) @binding(8) var<storage, read> args: DispatchArgs;
@group(0) @binding(18) var<storage, read> list_refs: array<vec2<u32>>;  // lanes/density.wgsl
// The neighbour list (lanes/search.wgsl) in vec2: a group's slot as (first, lanes 0 and 1),
// (first, lanes 2 and 3); a particle alone's entries as (first, bits).
@group(0) @binding(17) var<storage, read> neighbours: array<vec2<u32>>;
// The density groups whose list did not fit (lanes/density.wgsl), by their first sorted index,
// and the indirect dispatch over them (dense_args.count groups).
@group(0) @binding(7) var<storage, read_write> counters: Counters;
@group(0) @binding(25) var<storage, read> dense_groups: array<u32>;
@group(0) @binding(26) var<storage, read> dense_args: DispatchArgs;
@group(0) @binding(27) var<storage, read_write> dense_args_out: DispatchArgs;

// The force of each particle whose group's list fit, over that list, and its integration. The
// others (and all particles when there is no list) are simulate_particle_groups's.
@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle(@builtin(global_invocation_id) gid: vec3<u32>,
                     @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    let list = list_refs[i];
    if (list.y == LIST_OVERFLOW) {
        return;
    }
    let me = force_input(i);
    var sums = no_terms();
    // The density pass listed exactly the pairs within h, in the grid search's order: the
    // same sums as simulate_particle_groups gives, over about a fifth of the pairs.
    let count = list.y & 0xffu;
    let lane = (list.y >> 8u) & 7u;
    let single = (list.y & (1u << 11u)) != 0u;
    let eight = (list.y & (1u << 12u)) != 0u;
    let shift = 16u * (lane & 1u);
    // In vec2 units: a four-lane slot k holds lane pairs at 2 k and 2 k + 1, an eight-lane
    // slot at 4 k .. 4 k + 3, a single particle's entry k is at k.
    let at = 2u * list.x + 2u * (lane >> 2u) + ((lane >> 1u) & 1u);
    let stride = select(select(2u, 4u, eight), 1u, single);
    let last = select(NEIGHBOUR_ENTRIES, EIGHT_LANE_ENTRIES, eight) - 1u;
    var slots = list.y >> 16u;
    var window = 0u;
    var bits = 0u;
    for (var n = 0u; n < count; n++) {
        // The next slot is loaded every time and used when the last one is spent (a load
        // under a data-dependent condition is slower on llvmpipe, see the density pass).
        let k = min(firstTrailingBit(slots), last);
        let e = neighbours[at + stride * k];
        let refill = bits == 0u;
        window = select(window, e.x, refill);
        bits = select(bits, (e.y >> shift) & 0xffffu, refill);
        slots = select(slots, slots & (slots - 1u), refill);
        let j = window + firstTrailingBit(bits);
        bits &= bits - 1u;
        let other = force_input(j);
        let d = me.position - other.position;
        sums = add_terms(sums, pair_terms(i, me, j, other, d, dot(d, d)));
    }
    finish(i, me, sums);
}

// `sums` plus the terms of pair (i, j) when j is a neighbour of i (not i, closer than h), plus
// exactly +0 otherwise (a sum that starts at +0 is never -0, so adding +0 changes no bit).
fn add_if_neighbour(sums: PairTerms, i: u32, me: ForceInput, j: u32,
                    other: ForceInput) -> PairTerms {
    let d = me.position - other.position;
    let r2 = dot(d, d);
    let t = pair_terms(i, me, j, other, d, r2);
    let keep = j != i && r2 < u.h2;
    return add_terms(sums, PairTerms(select(vec3<f32>(0.0), t.pressure, keep),
                                     select(vec3<f32>(0.0), t.viscosity, keep),
                                     select(vec2<f32>(0.0), t.heat, keep)));
}

// One invocation: the indirect dispatch over the groups whose list did not fit.
@compute @workgroup_size(1)
fn dense_dispatch_args() {
    dense_args_out = dispatch_over(atomicLoad(&counters.dense_groups));
}

// The force by grid search for a density group whose list did not fit (dense smoke: more
// windows of candidates than its list has slots; all groups without a list): the up to
// 2 GROUP_SIZE particles from sorted index `first`, as eight lanes. Each candidate's record is
// loaded once for all of them (on llvmpipe a load is a loop over the SIMD lanes: a search per
// particle, as before, made the force pass 3x slower in a dense box, eight lanes instead of
// four another 16-18 % lower). Each particle's sum meets the candidates in its own search's
// order (the rows of the lanes' box are a superset, in the same order) and adds +0 for those
// that are not its neighbours: the list's sums, to the bit.
@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_groups(@builtin(global_invocation_id) gid: vec3<u32>,
                            @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = linear_index(gid, nwg);
    if (k >= dense_args.count) {
        return;
    }
    let first = dense_groups[k];
    let me0 = force_input(first);
    let c = cell_coords(me0.position);
    // The second four, or the first again (their sums dropped) in a group of four or less.
    let lanes = group_lanes(first, cell_index(c));
    let ids = lanes.ids;
    let ids2 = lanes.ids2;
    let valid2 = lanes.valid2;
    let me1 = force_input(ids.y);
    let me2 = force_input(ids.z);
    let me3 = force_input(ids.w);
    let me4 = force_input(ids2.x);
    let me5 = force_input(ids2.y);
    let me6 = force_input(ids2.z);
    let me7 = force_input(ids2.w);
    let lo3 = min(min(min(me0.position, me1.position), min(me2.position, me3.position)),
                  min(min(me4.position, me5.position), min(me6.position, me7.position)));
    let hi3 = max(max(max(me0.position, me1.position), max(me2.position, me3.position)),
                  max(max(me4.position, me5.position), max(me6.position, me7.position)));
    let zero = no_terms();
    var s0 = zero;
    var s1 = zero;
    var s2 = zero;
    var s3 = zero;
    var s4 = zero;
    var s5 = zero;
    var s6 = zero;
    var s7 = zero;
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(lo3, hi3, y, z);
            for (var j = range.x; j < range.y; j++) {
                let other = force_input(j);
                s0 = add_if_neighbour(s0, ids.x, me0, j, other);
                s1 = add_if_neighbour(s1, ids.y, me1, j, other);
                s2 = add_if_neighbour(s2, ids.z, me2, j, other);
                s3 = add_if_neighbour(s3, ids.w, me3, j, other);
                s4 = add_if_neighbour(s4, ids2.x, me4, j, other);
                s5 = add_if_neighbour(s5, ids2.y, me5, j, other);
                s6 = add_if_neighbour(s6, ids2.z, me6, j, other);
                s7 = add_if_neighbour(s7, ids2.w, me7, j, other);
            }
        }
    }
    let valid = lanes.valid;
    finish(ids.x, me0, s0);
    if (valid.y) {
        finish(ids.y, me1, s1);
    }
    if (valid.z) {
        finish(ids.z, me2, s2);
    }
    if (valid.w) {
        finish(ids.w, me3, s3);
    }
    if (valid2.x) {
        finish(ids2.x, me4, s4);
    }
    if (valid2.y) {
        finish(ids2.y, me5, s5);
    }
    if (valid2.z) {
        finish(ids2.z, me6, s6);
    }
    if (valid2.w) {
        finish(ids2.w, me7, s7);
    }
}
