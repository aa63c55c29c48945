// Stages 2 and 4 of the seed: grid_particle_divide (cell index per particle, the GridList) and
// grid_particle_find_start (the StartIndexList from the sorted GridList, each cell ordered by
// slot with the copy of the particles into ParticlePoolSorted, and the list of density
// groups). The sort of stage 3 is sort.wgsl.
#include "grid_bindings.wgsl"
#include "group_range.wgsl"

@group(0) @binding(11) var<storage, read_write> args_out: DispatchArgs;
// The density groups by the sorted index where each starts (sph_density.wgsl reads them; see
// grid_order_copy), in three lists of one buffer of capacity + capacity / 4 entries (u.capacity
// = n): the groups of more than GROUP_SIZE particles from 0 up (Counters.groups of them, at
// most n / 5), those of at most GROUP_SIZE from n - 1 down (Counters.four_groups; with the
// first list at most n together, a particle a group at least) and the wide groups from n up
// (Counters.wide_groups, at most n / 4: a wide cell of s >= 8 particles has ceil(s / 8) <= s / 4
// groups). The indirect dispatches over each list.
@group(0) @binding(21) var<storage, read_write> groups: array<u32>;
@group(0) @binding(23) var<storage, read_write> group_args_out: DispatchArgs;
@group(0) @binding(31) var<storage, read_write> wide_args_out: DispatchArgs;
@group(0) @binding(33) var<storage, read_write> four_args_out: DispatchArgs;
// ParticlePoolSorted (SortedParticle) as two vec4 a particle, for the copy in grid_order_copy:
// two stores instead of one per field (on llvmpipe each is a loop over the SIMD lanes).
@group(0) @binding(2) var<storage, read_write> sorted4: array<vec4<f32>>;
// The GridList values before grid_order_copy orders each cell: the counting build's scatter
// writes them here, the bitonic build's sorted values are copied here.
@group(0) @binding(15) var<storage, read> unordered: array<u32>;

@compute @workgroup_size(SIM_WORKGROUP)
fn grid_particle_divide(@builtin(global_invocation_id) gid: vec3<u32>,
                        @builtin(num_workgroups) nwg: vec3<u32>) {
    let slot = linear_index(gid, nwg);
    if (slot >= u.capacity) {
        return;
    }
    let c = grid_cell(slot);
    if (c == INVALID) {
        return;
    }
    let at = atomicAdd(&counters.grid, 1u);
    grid_keys[at] = c;
    grid_values[at] = slot;
}

// Is sorted GridList entry i the first of its cell?
fn first_of_cell(i: u32) -> bool {
    return i == 0u || grid_keys[i - 1u] != grid_keys[i];
}

// The StartIndexList from the sorted GridList, for the bitonic build (the counting build's
// prefix sum writes it): the first particle of a cell writes its start for the cell and for
// the empty cells before it, the last particle the count for the empty cells after it and
// for the end. The list was cleared (no particles: every cell starts and ends at 0).
@compute @workgroup_size(SIM_WORKGROUP)
fn grid_particle_find_start(@builtin(global_invocation_id) gid: vec3<u32>,
                            @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    let n = atomicLoad(&counters.grid);
    if (i >= n) {
        return;
    }
    let key = grid_keys[i];
    if (first_of_cell(i)) {
        // (Not a select(): it would read grid_keys[i - 1] for i = 0 too.)
        var c = 0u;
        if (i > 0u) {
            c = grid_keys[i - 1u] + 1u;
        }
        for (; c <= key; c++) {
            starts[c] = i;
        }
    }
    if (i + 1u == n) {
        for (var c = key + 1u; c < arrayLength(&starts); c++) {
            starts[c] = n;
        }
    }
}

// Within a cell the GridList order so far follows the order the atomics ran in, which on most
// GPUs (and across llvmpipe's threads) differs from run to run; the neighbour sums, and with
// them the simulation, would differ by rounding. Each cell's slots are ordered ascending here
// (from the copy of the GridList values in `unordered`), whichever build made the list, and
// each particle is copied to its place in ParticlePoolSorted: a particle's place in its cell
// is the number of smaller slots there (cells hold a few particles; no branch depends on the
// data, which llvmpipe would pay per SIMD lane).
//
// The same pass lists the density groups: each group range (group_range.wgsl: a cell, or a
// pair of x-neighbour cells) cut into runs of 2 GROUP_SIZE from its start (the last run may be
// shorter), so every particle is in exactly one; the runs of a cell of WIDE_CELL or more
// particles (the wide groups) in a list of their own, the other groups by size: one vec4 of
// lanes or two (sph_density.wgsl: a pipeline for each).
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
    let wide = range.y - range.x >= WIDE_CELL;
    let from_range = group_range(key, range);
    if ((i - from_range.x) % (2u * GROUP_SIZE) == 0u) {
        if (wide) {
            groups[u.capacity + atomicAdd(&counters.wide_groups, 1u)] = i;
        } else if (i + GROUP_SIZE < from_range.y) {  // sph_search.wgsl: group_lanes' `eight`
            groups[atomicAdd(&counters.groups, 1u)] = i;
        } else {
            groups[u.capacity - 1u - atomicAdd(&counters.four_groups, 1u)] = i;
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
    sorted4[2u * place] = vec4<f32>(pool[slot].position, 0.0);
    sorted4[2u * place + 1u] = vec4<f32>(pool[slot].velocity, 0.0);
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
