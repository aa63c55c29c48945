// The buffers both grid builds (bitonic.wgsl: the report's; counting.wgsl) write,
// at the binding numbers of pywgsmoke/sim/bindings.py.
#include "sim/common.wgsl"
#include "sim/release.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(1) var<storage, read_write> pool: array<Particle>;
@group(0) @binding(4) var<storage, read_write> grid_keys: array<u32>;
@group(0) @binding(5) var<storage, read_write> grid_values: array<u32>;
// StartIndexList: where each cell's particles start in the sorted GridList, num_cells + 1
// entries (the last is the count): cell c holds starts[c] .. starts[c + 1], an empty cell
// starts where the next one does. The counting build's prefix sum is exactly this.
@group(0) @binding(6) var<storage, read_write> starts: array<u32>;
@group(0) @binding(7) var<storage, read_write> counters: Counters;
// A bit per slot: set when released this step (release.wgsl).
@group(0) @binding(15) var<storage, read_write> released: array<atomic<u32>>;

// The cell of the particle in `slot` this step, or INVALID when it is not in the grid: a free
// slot is not; a particle outside the grid (or not a number) is not either and goes back to
// the DeadList, as the report does. The two fields are loaded once each (on llvmpipe every load
// is a loop over the SIMD lanes, and `pool[slot]` whole would be six).
fn grid_cell(slot: u32) -> u32 {
    if (!(pool[slot].lifetime > 0.0)) {
        return INVALID;
    }
    let position = pool[slot].position;
    if (!inside_domain(position)) {
        pool[slot].lifetime = 0.0;
        release_slot(slot);
        return INVALID;
    }
    return cell_index(cell_coords(position));
}
