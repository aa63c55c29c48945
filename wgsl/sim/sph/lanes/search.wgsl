// What the lane path's passes share (lanes/density.wgsl, lanes/force.wgsl) beyond the plain
// search (sim/sph/search.wgsl): the density groups' members and the neighbour list's layout.
#include "sim/sph/search.wgsl"
#include "sim/sph/lanes/groups.wgsl"

// The neighbour list the density pass writes and the force pass reads (when NEIGHBOUR_LIST is
// set), kept per density group in the LIST_SLOTS vec4 a particle from the group's first
// sorted index f on: neighbours[LIST_SLOTS * f ..]. A group of two or more (room for
// NEIGHBOUR_ENTRIES slots) has a slot for each window of LIST_WINDOW candidates that holds a
// neighbour of one of its lanes: (first, lane 0 bits | lane 1 bits << 16, first, lane 2 bits |
// lane 3 bits << 16), `first` the window's first sorted index and bit b of a lane standing for
// sorted particle first + b; a group of more than four has two vec4 a slot (EIGHT_LANE_ENTRIES).
// A particle alone in its group (room for half as much) has an entry (first, bits) a window,
// two to a vec4. Slots and entries follow the grid search's order (rows, then j ascending), so
// the force pass meets each particle's pairs in the order its own search would. Per sorted
// particle i, list_refs[i] = (LIST_SLOTS * f, count | lane << 8 | single << 11 | eight << 12 |
// slots << 16): its neighbour count, its lane (0-7), whether it is alone, whether its group has
// eight-lane slots, and a bit per slot (entry) that holds any of its neighbours; LIST_OVERFLOW
// in .y means the list did not fit (more windows than slots but the spare): the force pass
// searches the grid again for i's group (lanes/force.wgsl: simulate_particle_groups).
// The first index is in a slot twice so that the force pass reads what one lane needs as one
// vec2 (lanes/force.wgsl): on llvmpipe a load of another invocation's data costs a loop over the SIMD
// lanes and a bounds check per component, and the density pass stores one vec4 a window for
// all four lanes (a store costs per SIMD lane, whatever its width; tools/access_cost.py).

// Four lanes of a density group (lanes/order_copy.wgsl): the particles from sorted index
// `first` up to `end` (the group's end), at most GROUP_SIZE, one per vec4 lane. Lanes past
// `end` repeat its last particle (their results are dropped); with `first >= end` no lane is
// valid (and the ids are not to be used).
struct GroupMembers {
    ids: vec4<u32>,
    valid: vec4<bool>,
}

fn group_members(first: u32, end: u32) -> GroupMembers {
    let size = select(0u, min(end - first, GROUP_SIZE), end > first);
    let lanes = vec4<u32>(0u, 1u, 2u, 3u);
    return GroupMembers(min(vec4<u32>(first) + lanes, vec4<u32>(first + size - 1u)),
                        lanes < vec4<u32>(size));
}

// The eight lanes of the density group that starts at sorted index `first` in cell `key`, as
// two vec4: its first four particles, and the next four when `eight` (more than four), else
// the first four again (their results are dropped: valid2 is all false). The group ends where
// its range does (lanes/groups.wgsl), at most 2 GROUP_SIZE on.
struct GroupLanes {
    ids: vec4<u32>,
    valid: vec4<bool>,
    ids2: vec4<u32>,
    valid2: vec4<bool>,
    eight: bool,
}

fn group_lanes(first: u32, key: u32) -> GroupLanes {
    let end = min(group_range(key, vec2<u32>(starts[key], starts[key + 1u])).y,
                  first + 2u * GROUP_SIZE);
    let members = group_members(first, end);
    let eight = first + GROUP_SIZE < end;
    let next = group_members(first + GROUP_SIZE, end);
    return GroupLanes(members.ids, members.valid, select(members.ids, next.ids, vec4<bool>(eight)),
                      next.valid & vec4<bool>(eight), eight);
}
