// The counting-sort grid build, an alternative to stages 2-4 (divide, bitonic sort,
// find_start) that the numbers favour (docs/benchmarks.md): an atomic count per cell that also
// hands each particle its rank inside the cell, an exclusive prefix sum over the cells
// (scan.wgsl), then a scatter to start + rank. The rest (ordering within cells, the
// StartIndexList, the copy into ParticlePoolSorted) is order_copy.wgsl's, shared with the bitonic
// build. O(n + cells) instead of O(n log^2 n).
#include "sim/grid/bindings.wgsl"

@group(0) @binding(12) var<storage, read_write> cell_counts: array<atomic<u32>>;
// Per ParticlePool slot: its cell (INVALID when not in the grid) and its rank inside the cell,
// one vec2 (one store and one load instead of two of each).
@group(0) @binding(13) var<storage, read_write> slot_cell: array<vec2<u32>>;
// The GridList values in the order the atomics ran (order_copy.wgsl: grid_order_copy orders each
// cell from these).
@group(0) @binding(14) var<storage, read_write> unordered: array<u32>;

@compute @workgroup_size(SIM_WORKGROUP)
fn grid_count_divide(@builtin(global_invocation_id) gid: vec3<u32>,
                     @builtin(num_workgroups) nwg: vec3<u32>) {
    let slot = linear_index(gid, nwg);
    if (slot >= u.capacity) {
        return;
    }
    let c = grid_cell(slot);
    var rank = 0u;
    if (c != INVALID) {
        rank = atomicAdd(&cell_counts[c], 1u);
    }
    slot_cell[slot] = vec2<u32>(c, rank);
}

@compute @workgroup_size(SIM_WORKGROUP)
fn grid_scatter(@builtin(global_invocation_id) gid: vec3<u32>,
                @builtin(num_workgroups) nwg: vec3<u32>) {
    let slot = linear_index(gid, nwg);
    if (slot >= u.capacity) {
        return;
    }
    let cell_rank = slot_cell[slot];
    if (cell_rank.x == INVALID) {
        return;
    }
    let at = starts[cell_rank.x] + cell_rank.y;
    grid_keys[at] = cell_rank.x;
    unordered[at] = slot;
}
