// Stages 5 and 6 of the seed, simulate_particle_density (eq. 2) and
// simulate_particle_pressure (eq. 6), in one pass over ParticlePoolSorted (grid order, for
// memory locality) in the density groups of sim/grid/order_copy.wgsl: a particle's pressure depends on its
// own density only, so it is written with it (a pass of its own cost 0.5 ms at 50k on
// llvmpipe for two stores a particle). The pass also writes the neighbour list that the force
// pass reads (lanes/search.wgsl).
#include "sim/sph/lanes/search.wgsl"

// ParticlePoolSorted. The candidate loop reads only `position`, a vec3 (on llvmpipe a load
// costs a bounds check per component and SIMD lane, used or not); the pass writes `density`
// and `pressure` of its own particles, which no invocation reads here.
@group(0) @binding(2) var<storage, read_write> sorted: array<SortedParticle>;
// Per sorted particle, its reference into the neighbour list (lanes/search.wgsl).
@group(0) @binding(18) var<storage, read_write> list_refs: array<vec2<u32>>;
@group(0) @binding(17) var<storage, read_write> neighbours: array<vec4<u32>>;
// The density groups (sim/grid/order_copy.wgsl: grid_order_copy): the sorted index of each group's first
// particle, in three lists; group_args.count of them in the list of this pipeline's kind
// (FOUR_LANES: the groups of at most GROUP_SIZE, from u.capacity - 1 down; else the bigger
// ones, from 0 up).
@group(0) @binding(19) var<storage, read> groups: array<u32>;
@group(0) @binding(20) var<storage, read> group_args: DispatchArgs;
// The groups whose list does not fit, by their first sorted index, Counters.dense_groups of
// them: the force pass searches the grid for those (lanes/force.wgsl: simulate_particle_groups).
@group(0) @binding(7) var<storage, read_write> counters: Counters;
@group(0) @binding(25) var<storage, read_write> dense_groups: array<u32>;
// The wide groups (order_copy.wgsl), from u.capacity on in `groups`, wide_args.count of them.
@group(0) @binding(23) var<storage, read> wide_args: DispatchArgs;

// What candidate q (world m) adds to the density sums of four lanes at (px, py, pz): (h^2 -
// r^2)^3 where r < h, else 0; and r^2. Written out as w_poly6(dot(d, d), h2, 1) is for one
// particle: the same operations, so the same rounding.
struct Poly6Lanes {
    cube: vec4<f32>,
    r2: vec4<f32>,
}

fn poly6_lanes(px: vec4<f32>, py: vec4<f32>, pz: vec4<f32>, q: vec3<f32>,
               h2: vec4<f32>) -> Poly6Lanes {
    let dx = px - q.x;
    let dy = py - q.y;
    let dz = pz - q.z;
    let r2 = dx * dx + dy * dy + dz * dz;
    let d = max(h2 - r2, vec4<f32>(0.0));
    return Poly6Lanes(d * d * d, r2);
}

// A group's positions (world m), lane by lane (x, y and z of the first and of the second vec4
// of lanes), and the box around all eight.
struct LanePositions {
    px: vec4<f32>,
    py: vec4<f32>,
    pz: vec4<f32>,
    qx: vec4<f32>,
    qy: vec4<f32>,
    qz: vec4<f32>,
    lo3: vec3<f32>,
    hi3: vec3<f32>,
}

fn lane_positions(lanes: GroupLanes, p0: vec3<f32>) -> LanePositions {
    let p1 = sorted[lanes.ids.y].position;
    let p2 = sorted[lanes.ids.z].position;
    let p3 = sorted[lanes.ids.w].position;
    let p4 = sorted[lanes.ids2.x].position;
    let p5 = sorted[lanes.ids2.y].position;
    let p6 = sorted[lanes.ids2.z].position;
    let p7 = sorted[lanes.ids2.w].position;
    return LanePositions(
        vec4<f32>(p0.x, p1.x, p2.x, p3.x), vec4<f32>(p0.y, p1.y, p2.y, p3.y),
        vec4<f32>(p0.z, p1.z, p2.z, p3.z), vec4<f32>(p4.x, p5.x, p6.x, p7.x),
        vec4<f32>(p4.y, p5.y, p6.y, p7.y), vec4<f32>(p4.z, p5.z, p6.z, p7.z),
        min(min(min(p0, p1), min(p2, p3)), min(min(p4, p5), min(p6, p7))),
        max(max(max(p0, p1), max(p2, p3)), max(max(p4, p5), max(p6, p7))));
}

// The density (kg/m^3) and the list reference of the particles of one vec4 of lanes, and their
// pressure (eq. 6, clamped at 0 by default: docs/physics.md), for the lanes that are valid.
fn store_densities(ids: vec4<u32>, valid: vec4<bool>, sum: vec4<f32>, base: u32,
                   word: vec4<u32>) {
    let rho = u.particle_mass * u.poly6 * sum;
    var pressure = u.stiffness * (rho - vec4<f32>(u.rest_density));
    if (CLAMP_PRESSURE) {
        pressure = max(pressure, vec4<f32>(0.0));
    }
    sorted[ids.x].density = rho.x;
    sorted[ids.x].pressure = pressure.x;
    list_refs[ids.x] = vec2<u32>(base, word.x);
    if (valid.y) {
        sorted[ids.y].density = rho.y;
        sorted[ids.y].pressure = pressure.y;
        list_refs[ids.y] = vec2<u32>(base, word.y);
    }
    if (valid.z) {
        sorted[ids.z].density = rho.z;
        sorted[ids.z].pressure = pressure.z;
        list_refs[ids.z] = vec2<u32>(base, word.z);
    }
    if (valid.w) {
        sorted[ids.w].density = rho.w;
        sorted[ids.w].pressure = pressure.w;
        list_refs[ids.w] = vec2<u32>(base, word.w);
    }
}

// The neighbour bits of one window of candidates [first, first + LIST_WINDOW) for the
// group's four lanes: self bits cleared, zero for lanes that are not particles.
fn lane_bits(ids: vec4<u32>, valid: vec4<bool>, first: u32, bits: vec4<u32>) -> vec4<u32> {
    let rel = ids - vec4<u32>(first);  // wraps past LIST_WINDOW for ids before the window
    let self_bit = select(vec4<u32>(0u), vec4<u32>(1u) << (rel & vec4<u32>(LIST_WINDOW - 1u)),
                          rel < vec4<u32>(LIST_WINDOW));
    return select(vec4<u32>(0u), bits & ~self_bit, valid);
}

// Density (eq. 2) for a group of up to 2 GROUP_SIZE particles of a cell or of a pair of cells
// (lanes/groups.wgsl: group_range), as two vec4 of lanes: every candidate position is loaded once
// for the eight, which is what the neighbour search costs (on llvmpipe a load of another
// invocation's data is a loop over the SIMD lanes: groups of four of one cell took a third
// more time). The rows searched cover the group's bounding box grown by h, a superset of each
// particle's own search in the same order; the candidates beyond h add exactly 0, so every
// sum is the one the particle's own search gives, to the bit.
// Two pipelines of this entry point: FOUR_LANES for the groups of at most GROUP_SIZE (half the
// groups of the bench cube), with the second vec4 of lanes compiled out, a fifth less time a
// group; the other for the groups of more, whose second vec4 is never empty.
@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_density(@builtin(global_invocation_id) gid: vec3<u32>,
                             @builtin(num_workgroups) nwg: vec3<u32>) {
    let g = linear_index(gid, nwg);
    if (g >= group_args.count) {
        return;
    }
    var first: u32;
    if (FOUR_LANES) {
        first = groups[u.capacity - 1u - g];
    } else {
        first = groups[g];
    }
    let p0 = sorted[first].position;
    let c = cell_coords(p0);
    // More than four: the list's eight-lane slots (lanes/search.wgsl). grid_order_copy sorted
    // the groups by the same test as group_lanes' `eight`; as a constant, it compiles out
    // what the other kind needs.
    let lanes = group_lanes(first, cell_index(c));
    let ids = lanes.ids;
    let valid = lanes.valid;
    let ids2 = lanes.ids2;
    let valid2 = lanes.valid2;
    let eight = !FOUR_LANES;
    let at = lane_positions(lanes, p0);
    let h2 = vec4<f32>(u.h2);
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    let listed = NEIGHBOUR_LIST;
    // Without a list a row needs no windows: one window longer than any row.
    let width = select(0x40000000u, LIST_WINDOW, listed);
    // The list's room: LIST_SLOTS a particle, from the group's first (lanes/search.wgsl).
    let base = LIST_SLOTS * first;
    let single = !valid.y;
    let entries = select(NEIGHBOUR_ENTRIES, EIGHT_LANE_ENTRIES, eight);
    var sum = vec4<f32>(0.0);
    var sum2 = vec4<f32>(0.0);
    var slot = 0u;
    var prev = vec2<u32>(0u);   // a single particle's last entry: the first half of its pair
    var slots = vec4<u32>(0u);   // per lane: the slots that hold its neighbours
    var slots2 = vec4<u32>(0u);
    var count = vec4<u32>(0u);
    var count2 = vec4<u32>(0u);
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(at.lo3, at.hi3, y, z);
            // Windows of LIST_WINDOW candidates, one neighbour bit each. (On llvmpipe an `if`
            // runs its body under a lane mask whatever the condition: the list stores sit
            // outside the candidate loop so that they run once a window, not once a candidate.)
            for (var window = range.x; window < range.y; window += width) {
                var bits = vec4<u32>(0u);
                var bits2 = vec4<u32>(0u);
                for (var j = window; j < min(window + width, range.y); j++) {
                    // The self term j = i is included (eq. 2).
                    let q = sorted[j].position;
                    let bit = vec4<u32>(1u << (j - window));
                    let w = poly6_lanes(at.px, at.py, at.pz, q, h2);
                    sum += w.cube;
                    bits |= select(vec4<u32>(0u), bit, w.r2 < h2);
                    if (!FOUR_LANES) {
                        let w2 = poly6_lanes(at.qx, at.qy, at.qz, q, h2);
                        sum2 += w2.cube;
                        bits2 |= select(vec4<u32>(0u), bit, w2.r2 < h2);
                    }
                }
                if (listed) {
                    // Written whether the window holds a neighbour or not (at the next free
                    // slot, which the next window then overwrites; at the spare when the list
                    // is full): on llvmpipe a store under a data-dependent condition costs a
                    // mispredicted branch per SIMD lane, a plain one does not.
                    let lb = lane_bits(ids, valid, window, bits);
                    let lb2 = lane_bits(ids2, valid2, window, bits2);
                    // A single particle's entry paired with the one before (an odd entry
                    // completes the pair, an even one starts it), or a slot of four lanes, or
                    // one of eight (two vec4).
                    let entry = vec2<u32>(window, lb.x);
                    let pair = select(vec4<u32>(entry, entry), vec4<u32>(prev, entry),
                                      (slot & 1u) == 1u);
                    let k = min(slot, entries - 1u);
                    let slot_lanes = vec4<u32>(window, lb.x | (lb.y << 16u), window,
                                               lb.z | (lb.w << 16u));
                    let lanes2 = vec4<u32>(window, lb2.x | (lb2.y << 16u), window,
                                           lb2.z | (lb2.w << 16u));
                    let to = select(select(k, 2u * k, eight), k / 2u, single);
                    if (eight) {
                        neighbours[base + to + 1u] = lanes2;
                    }
                    neighbours[base + to] = select(slot_lanes, pair, single);
                    let held = lb != vec4<u32>(0u);
                    let held2 = lb2 != vec4<u32>(0u);
                    prev = select(prev, entry, held.x);
                    let bit = vec4<u32>(1u << (slot & 31u));
                    slots |= select(vec4<u32>(0u), bit, held);
                    slots2 |= select(vec4<u32>(0u), bit, held2);
                    count += countOneBits(lb);
                    count2 += countOneBits(lb2);
                    slot += select(0u, 1u, any(held) || any(held2));
                }
            }
        }
    }
    // Without a list every group is simulate_particle_groups's.
    let overflow = !listed || slot > entries - 1u;
    let kind = select(0u, 1u << 11u, single) | select(0u, 1u << 12u, eight);
    let lane_of = vec4<u32>(0u, 1u, 2u, 3u) << vec4<u32>(8u);
    let word = select(count | lane_of | vec4<u32>(kind) | (slots << vec4<u32>(16u)),
                      vec4<u32>(LIST_OVERFLOW), vec4<bool>(overflow));
    let word2 = select(count2 | (lane_of + vec4<u32>(4u << 8u)) | vec4<u32>(kind)
                       | (slots2 << vec4<u32>(16u)), vec4<u32>(LIST_OVERFLOW),
                       vec4<bool>(overflow));
    store_densities(ids, valid, sum, base, word);
    if (eight) {
        store_densities(ids2, valid2, sum2, base, word2);
    }
    if (overflow) {
        dense_groups[atomicAdd(&counters.dense_groups, 1u)] = first;
    }
}

// Density (eq. 2) for a wide group: up to 2 GROUP_SIZE particles of a cell of WIDE_CELL or more,
// as two vec4 of lanes, each candidate position loaded once for the eight (in such a cell a
// group's box is most of the cell either way, so eight lanes search hardly more than four:
// on llvmpipe the pass took a third less time for the same densities in a dense box). Such a
// cell is too dense for the neighbour list, so none is written: the group goes straight to
// the force pass's grid search as a pair of groups (lanes/force.wgsl). The same sums, to the bit, as
// the narrow pass gives (the rows of the box of eight are a superset, in the same order).
@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_density_wide(@builtin(global_invocation_id) gid: vec3<u32>,
                                  @builtin(num_workgroups) nwg: vec3<u32>) {
    let g = linear_index(gid, nwg);
    if (g >= wide_args.count) {
        return;
    }
    let first = groups[u.capacity + g];
    let p0 = sorted[first].position;
    let c = cell_coords(p0);
    // A wide cell is its own group range: the group ends with the cell, eight on at most.
    let lanes = group_lanes(first, cell_index(c));
    let at = lane_positions(lanes, p0);
    let h2 = vec4<f32>(u.h2);
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    var sum = vec4<f32>(0.0);
    var sum2 = vec4<f32>(0.0);
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(at.lo3, at.hi3, y, z);
            for (var j = range.x; j < range.y; j++) {
                let q = sorted[j].position;
                sum += poly6_lanes(at.px, at.py, at.pz, q, h2).cube;
                sum2 += poly6_lanes(at.qx, at.qy, at.qz, q, h2).cube;
            }
        }
    }
    let word = vec4<u32>(LIST_OVERFLOW);
    store_densities(lanes.ids, lanes.valid, sum, 0u, word);
    if (lanes.eight) {
        store_densities(lanes.ids2, lanes.valid2, sum2, 0u, word);
    }
    dense_groups[atomicAdd(&counters.dense_groups, 1u)] = first;
}
