// The end of both grid builds: each cell ordered by slot and the particles copied into
// ParticlePoolSorted in that order; then the indirect dispatch size of the SPH passes. The
// lane path's variant of both entry points also lists its density groups
// (sim/sph/lanes/order_copy.wgsl).
#include "sim/grid/bindings.wgsl"

@group(0) @binding(11) var<storage, read_write> args_out: DispatchArgs;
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
// data, which llvmpipe would pay per SIMD lane). This is that copy, for sorted particle i of
// the cell whose GridList range is `range`.
fn copy_in_order(i: u32, range: vec2<u32>) {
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
    if (HEAT_MIXING) {
        // T' in the array after the records (layout.py), four to a vec4: one scalar store.
        sorted[2u * u.capacity + (place >> 2u)][place & 3u] = pool[slot].temperature;
    }
}

@compute @workgroup_size(SIM_WORKGROUP)
fn grid_order_copy(@builtin(global_invocation_id) gid: vec3<u32>,
                   @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= atomicLoad(&counters.grid)) {
        return;
    }
    let key = grid_keys[i];
    copy_in_order(i, vec2<u32>(starts[key], starts[key + 1u]));
}

// One invocation: the indirect dispatch size over the particles in the grid (the SPH passes';
// the grid build's passes run over the slots in use and stop at Counters.grid, so no dispatch
// of its own is needed for these).
@compute @workgroup_size(1)
fn grid_dispatch_args() {
    args_out = dispatch_over(atomicLoad(&counters.grid));
}
