// Stages 2 and 4 of the seed: grid_particle_divide (cell index per particle, the GridList) and
// grid_particle_find_start (StartIndexList from the sorted GridList, and the copy of the
// particles into ParticlePoolSorted). The sort of stage 3 is sort.wgsl.
#include "grid_bindings.wgsl"

@group(0) @binding(8) var<storage, read> args: DispatchArgs;
@group(0) @binding(11) var<storage, read_write> args_out: DispatchArgs;

@compute @workgroup_size(SIM_WORKGROUP)
fn grid_particle_divide(@builtin(global_invocation_id) gid: vec3<u32>,
                        @builtin(num_workgroups) nwg: vec3<u32>) {
    let slot = linear_index(gid, nwg);
    if (slot >= u.capacity || !in_grid(slot)) {
        return;
    }
    let at = atomicAdd(&counters.grid, 1u);
    grid_keys[at] = cell_index(cell_coords(pool[slot].position));
    grid_values[at] = slot;
}

// One invocation: the indirect dispatch size over the particles now in the grid.
@compute @workgroup_size(1)
fn grid_dispatch_args() {
    let n = atomicLoad(&counters.grid);
    let groups = (n + SIM_WORKGROUP - 1u) / SIM_WORKGROUP;
    let x = min(groups, MAX_GROUPS_X);
    let y = select(1u, (groups + MAX_GROUPS_X - 1u) / MAX_GROUPS_X, groups > 0u);
    args_out = DispatchArgs(x, select(0u, y, groups > 0u), 1u, n);
}

// Is sorted GridList entry i the first of its cell?
fn first_of_cell(i: u32) -> bool {
    return i == 0u || grid_keys[i - 1u] != grid_keys[i];
}

// Within a cell the GridList order so far follows the order the atomics ran in, which on most
// GPUs (and across llvmpipe's threads) differs from run to run; the neighbour sums, and with
// them the simulation, would differ by rounding. Each cell's slots are ordered ascending here:
// the same particles give the same GridList every run, whichever build made it.
@compute @workgroup_size(SIM_WORKGROUP)
fn grid_order_cells(@builtin(global_invocation_id) gid: vec3<u32>,
                    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    let n = args.count;
    if (i >= n) {
        return;
    }
    if (!first_of_cell(i)) {
        return;
    }
    let key = grid_keys[i];
    var end = i + 1u;
    while (end < n && grid_keys[end] == key) {
        end++;
    }
    // Insertion sort: cells hold a few particles.
    for (var a = i + 1u; a < end; a++) {
        let v = grid_values[a];
        var b = a;
        while (b > i && grid_values[b - 1u] > v) {
            grid_values[b] = grid_values[b - 1u];
            b--;
        }
        grid_values[b] = v;
    }
}

// StartIndexList entries are dense: an empty cell gets (s, s) with s the start of the next
// non-empty cell, as the counting build's prefix sum gives. Then the cells x0..x1 of a row
// cover the sorted range cells[x0].x .. cells[x1].y, two loads whatever the row holds.
@compute @workgroup_size(SIM_WORKGROUP)
fn grid_particle_find_start(@builtin(global_invocation_id) gid: vec3<u32>,
                            @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    let n = args.count;
    if (i >= n) {
        return;
    }
    let key = grid_keys[i];
    if (first_of_cell(i)) {
        // The empty cells between the previous key and this one start (and end) here.
        // (Not a select(): it would read grid_keys[i - 1] for i = 0 too.)
        var c = 0u;
        if (i > 0u) {
            c = grid_keys[i - 1u] + 1u;
        }
        for (; c < key; c++) {
            cells[c] = vec2<u32>(i, i);
        }
        cells[key].x = i;
    }
    if (i + 1u == n || grid_keys[i + 1u] != key) {
        cells[key].y = i + 1u;
        if (i + 1u == n) {
            for (var c = key + 1u; c < arrayLength(&cells); c++) {
                cells[c] = vec2<u32>(n, n);
            }
        }
    }
    sorted[i] = pool[grid_values[i]];
}
