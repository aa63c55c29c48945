// The end of both grid builds: each cell ordered by slot, the particles copied into
// ParticlePoolSorted in that order, and (for the lane path) the density groups listed; then the
// indirect dispatch sizes of the SPH passes.
#include "sim/grid/bindings.wgsl"
#include "sim/grid/groups.wgsl"

@group(0) @binding(11) var<storage, read_write> args_out: DispatchArgs;
// The density groups by the sorted index where each starts (sim/sph/lanes/density.wgsl reads
// them; see grid_order_copy), in three lists of one buffer of capacity + capacity / 4 entries
// (u.capacity = n): the groups of more than GROUP_SIZE particles from 0 up (Counters.groups of
// them, at most n / 5), those of at most GROUP_SIZE from n - 1 down (Counters.four_groups;
// with the first list at most n together, a particle a group at least) and the wide groups
// from n up (Counters.wide_groups, at most n / 4: a wide cell of s >= 8 particles has
// ceil(s / 8) <= s / 4 groups). The indirect dispatches over each list.
@group(0) @binding(19) var<storage, read_write> groups: array<u32>;
@group(0) @binding(21) var<storage, read_write> group_args_out: DispatchArgs;
@group(0) @binding(24) var<storage, read_write> wide_args_out: DispatchArgs;
@group(0) @binding(22) var<storage, read_write> four_args_out: DispatchArgs;
// ParticlePoolSorted (SortedParticle) as two vec4 a particle, for the copy in grid_order_copy:
// two stores instead of one per field (on llvmpipe each is a loop over the SIMD lanes).
@group(0) @binding(2) var<storage, read_write> sorted: array<vec4<f32>>;
// The GridList values before grid_order_copy orders each cell: the counting build's scatter
// writes them here, the bitonic build's sorted values are copied here.
@group(0) @binding(14) var<storage, read> unordered: array<u32>;

// Within a cell the GridList order so far follows the order the atomics ran in, which on most
// GPUs (and across llvmpipe's threads) differs from run to run; the neighbour sums, and with
// them the simulation, would differ by rounding. Each cell's slots are ordered ascending here
// (from the copy of the GridList values in `unordered`), whichever build made the list, and
// each particle is copied to its place in ParticlePoolSorted: a particle's place in its cell
// is the number of smaller slots there (cells hold a few particles; no branch depends on the
// data, which llvmpipe would pay per SIMD lane).
//
// The same pass lists the density groups: each group range (groups.wgsl: a cell, or a
// pair of x-neighbour cells) cut into runs of 2 GROUP_SIZE from its start (the last run may be
// shorter), so every particle is in exactly one; the runs of a cell of WIDE_CELL or more
// particles (the wide groups) in a list of their own, the other groups by size: one vec4 of
// lanes or two (sim/sph/lanes/density.wgsl: a pipeline for each).
// The list's order follows the atomics, which changes no result (each group's depend on its
// particles only) but matters for speed: invocations next to each other in the sorted order
// append next to each other, so the density pass's neighbouring invocations search
// neighbouring cells (listing them in the counting build's scatter instead, in slot order,
// made the density pass 20 % slower).
@compute @workgroup_size(SIM_WORKGROUP)
fn grid_order_copy(@builtin(global_invocation_id) gid: vec3<u32>,
                   @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    // The count from the counters, not DispatchArgs: that keeps the pass within WebGPU's 8
    // storage buffers a stage.
    if (i >= atomicLoad(&counters.grid)) {
        return;
    }
    let key = grid_keys[i];
    let range = vec2<u32>(starts[key], starts[key + 1u]);
    if (DENSITY_GROUPS) {
        let wide = range.y - range.x >= WIDE_CELL;
        let from_range = group_range(key, range);
        if ((i - from_range.x) % (2u * GROUP_SIZE) == 0u) {
            if (wide) {
                groups[u.capacity + atomicAdd(&counters.wide_groups, 1u)] = i;
            } else if (i + GROUP_SIZE < from_range.y) {  // lanes/search.wgsl: group_lanes' `eight`
                groups[atomicAdd(&counters.groups, 1u)] = i;
            } else {
                groups[u.capacity - 1u - atomicAdd(&counters.four_groups, 1u)] = i;
            }
        }
    }
    let slot = unordered[i];
    var place = range.x;
    for (var k = range.x; k < range.y; k++) {
        place += select(0u, 1u, unordered[k] < slot);
    }
    grid_values[place] = slot;
    // Only the fields the step reads before it writes them: the density pass fills in density
    // and pressure (on llvmpipe a load costs per component, used or not).
    sorted[2u * place] = vec4<f32>(pool[slot].position, 0.0);
    sorted[2u * place + 1u] = vec4<f32>(pool[slot].velocity, 0.0);
}

// One invocation: the indirect dispatch sizes over the three lists of density groups, and
// over the particles in the grid (the force passes'; the grid build's passes run over the
// slots in use and stop at Counters.grid, so no dispatch of its own is needed for these).
@compute @workgroup_size(1)
fn group_dispatch_args() {
    args_out = dispatch_over(atomicLoad(&counters.grid));
    group_args_out = dispatch_over(atomicLoad(&counters.groups));
    wide_args_out = dispatch_over(atomicLoad(&counters.wide_groups));
    four_args_out = dispatch_over(atomicLoad(&counters.four_groups));
}
