// The report's grid build, stages 2 and 4 around the bitonic sort of stage 3 (sort.wgsl):
// grid_particle_divide (each particle's cell, appended to the GridList) and
// grid_particle_find_start (the StartIndexList from the sorted GridList). Each cell's order and
// the copy into ParticlePoolSorted follow in order_copy.wgsl, shared with the counting build.
#include "sim/grid/bindings.wgsl"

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
        for (var c = key + 1u; c <= u.num_cells; c++) {
            starts[c] = n;
        }
    }
}

