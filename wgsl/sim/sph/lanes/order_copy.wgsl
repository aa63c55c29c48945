// The lane path's end of the grid build: grid_order_copy (sim/grid/order_copy.wgsl) that also
// lists the density groups, and the dispatch sizes over those lists.
#include "sim/grid/order_copy.wgsl"
#include "sim/sph/lanes/groups.wgsl"

// The density groups by the sorted index where each starts (lanes/density.wgsl reads them),
// in three lists of one buffer of capacity + capacity / 4 entries (u.capacity = n): the
// groups of more than GROUP_SIZE particles from 0 up (Counters.groups of them, at most n / 5),
// those of at most GROUP_SIZE from n - 1 down (Counters.four_groups; with the first list at
// most n together, a particle a group at least) and the wide groups from n up
// (Counters.wide_groups, at most n / 4: a wide cell of s >= 8 particles has ceil(s / 8) <= s / 4
// groups). The indirect dispatches over each list.
@group(0) @binding(19) var<storage, read_write> groups: array<u32>;
@group(0) @binding(21) var<storage, read_write> group_args_out: DispatchArgs;
@group(0) @binding(24) var<storage, read_write> wide_args_out: DispatchArgs;
@group(0) @binding(22) var<storage, read_write> four_args_out: DispatchArgs;

// Each group range (groups.wgsl: a cell, or a pair of x-neighbour cells) is cut into runs of
// 2 GROUP_SIZE from its start (the last run may be shorter), so every particle is in exactly
// one; the runs of a cell of WIDE_CELL or more particles (the wide groups) in a list of their
// own, the other groups by size: one vec4 of lanes or two (lanes/density.wgsl: a pipeline for
// each). The list's order follows the atomics, which changes no result (each group's depend on
// its particles only) but matters for speed: invocations next to each other in the sorted
// order append next to each other, so the density pass's neighbouring invocations search
// neighbouring cells (listing them in the counting build's scatter instead, in slot order,
// made the density pass 20 % slower).
@compute @workgroup_size(SIM_WORKGROUP)
fn grid_order_copy_groups(@builtin(global_invocation_id) gid: vec3<u32>,
                          @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    // The count from the counters, not DispatchArgs: that keeps the pass within WebGPU's 8
    // storage buffers a stage.
    if (i >= atomicLoad(&counters.grid)) {
        return;
    }
    let key = grid_keys[i];
    let range = vec2<u32>(starts[key], starts[key + 1u]);
    let wide = range.y - range.x >= WIDE_CELL;
    let from_range = group_range(key, range);
    if ((i - from_range.x) % (2u * GROUP_SIZE) == 0u) {
        if (wide) {
            groups[u.capacity + atomicAdd(&counters.wide_groups, 1u)] = i;
        } else if (i + GROUP_SIZE < from_range.y) {  // search.wgsl: group_lanes' `eight`
            groups[atomicAdd(&counters.groups, 1u)] = i;
        } else {
            groups[u.capacity - 1u - atomicAdd(&counters.four_groups, 1u)] = i;
        }
    }
    copy_in_order(i, range);
}

// One invocation: the indirect dispatch sizes over the particles in the grid (the force
// passes') and over the three lists of density groups.
@compute @workgroup_size(1)
fn group_dispatch_args() {
    args_out = dispatch_over(atomicLoad(&counters.grid));
    group_args_out = dispatch_over(atomicLoad(&counters.groups));
    wide_args_out = dispatch_over(atomicLoad(&counters.wide_groups));
    four_args_out = dispatch_over(atomicLoad(&counters.four_groups));
}
