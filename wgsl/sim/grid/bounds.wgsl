// The grid fitted to the particles, before each grid build: grid_bounds finds the cells the
// living particles span (in cells of base_cell from grid_origin), grid_fit makes the grid
// that covers them with a cell to spare on every side, within the table of max_cells cells
// (coarser cells, a whole multiple of base_cell, where they span more). A step's cost then
// follows its particles, not the size of the scene (docs/physics.md, "The grid"). The grid is
// copied into SimUniforms' first fields (GridFrame) for every pass after it.
#include "sim/common.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(1) var<storage, read_write> pool: array<Particle>;
@group(0) @binding(29) var<storage, read_write> fit: GridFit;

var<workgroup> wg_lo: array<atomic<i32>, 3>;
var<workgroup> wg_hi: array<atomic<i32>, 3>;

const BIG: i32 = 0x7fffffff;

// The lattice cell of a particle in the release region; particles elsewhere are released by
// the grid build (grid_cell) and span nothing.
@compute @workgroup_size(SIM_WORKGROUP)
fn grid_bounds(@builtin(global_invocation_id) gid: vec3<u32>,
               @builtin(num_workgroups) nwg: vec3<u32>,
               @builtin(local_invocation_index) lid: u32) {
    if (lid < 3u) {
        atomicStore(&wg_lo[lid], BIG);
        atomicStore(&wg_hi[lid], -BIG);
    }
    workgroupBarrier();
    let slot = linear_index(gid, nwg);
    // Every invocation reaches the barriers; only the ones with a particle take part.
    if (slot < u.capacity && pool[slot].lifetime > 0.0) {
        let p = pool[slot].position;
        if (inside_domain(p)) {
            let c = vec3<i32>(floor((p - u.grid_origin) / u.base_cell));
            atomicMin(&wg_lo[0], c.x);
            atomicMin(&wg_lo[1], c.y);
            atomicMin(&wg_lo[2], c.z);
            atomicMax(&wg_hi[0], c.x);
            atomicMax(&wg_hi[1], c.y);
            atomicMax(&wg_hi[2], c.z);
        }
    }
    workgroupBarrier();
    // One global atomic a workgroup and axis, not one a particle.
    if (lid == 0u) {
        let lo = vec3<i32>(atomicLoad(&wg_lo[0]), atomicLoad(&wg_lo[1]), atomicLoad(&wg_lo[2]));
        let hi = vec3<i32>(atomicLoad(&wg_hi[0]), atomicLoad(&wg_hi[1]), atomicLoad(&wg_hi[2]));
        if (lo.x <= hi.x) {
            atomicMin(&fit.lo_x, lo.x);
            atomicMin(&fit.lo_y, lo.y);
            atomicMin(&fit.lo_z, lo.z);
            atomicMax(&fit.hi_x, hi.x);
            atomicMax(&fit.hi_y, hi.y);
            atomicMax(&fit.hi_z, hi.z);
        }
    }
}

// floor(a / b) for b > 0 (WGSL's / truncates toward zero).
fn floor_div(a: vec3<i32>, b: i32) -> vec3<i32> {
    let q = a / vec3<i32>(b);
    return q - select(vec3<i32>(0), vec3<i32>(1), (q * b) != a & a < vec3<i32>(0));
}

// The grid at coarsening s (cells of s base cells) over lattice cells lo..hi (base cells):
// a cell to spare on every side, the first cell's x even, so the lane path's pairs of
// x-neighbour cells (2m, 2m + 1) are the same pairs whatever grid the bounds gave.
fn grid_at(lo: vec3<i32>, hi: vec3<i32>, s: i32) -> GridFrame {
    var first = floor_div(lo, s) - vec3<i32>(1);
    first.x = first.x - (first.x & 1);
    let last = floor_div(hi, s) + vec3<i32>(1);
    let dims = vec3<u32>(last - first + vec3<i32>(1));
    return GridFrame(first, u.base_cell * f32(s), dims, dims.x * dims.y * dims.z);
}

// Whether the grid at coarsening s fits the table of max_cells cells (the product in f32:
// the spans are bounded by MAX_SPAN_CELLS, the product is not by i32).
fn fits(lo: vec3<i32>, hi: vec3<i32>, s: i32) -> bool {
    let d = vec3<f32>(grid_at(lo, hi, s).grid_dims);
    return d.x * d.y * d.z <= f32(u.max_cells);
}

// One invocation: the grid over this step's bounds. Bounds that would not fit the table at
// the finest cells coarsen the grid by the smallest whole factor that fits, found by doubling
// and then halving the interval (at most about 40 tries for spans up to MAX_SPAN_CELLS, whose
// grid at s = MAX_SPAN_CELLS has at most 5 cells an axis): exact (the search still reaches h:
// cell_reach cells of at least h / cell_reach) and slower only for as long as the particles
// spread that far.
@compute @workgroup_size(1)
fn grid_fit() {
    var lo = vec3<i32>(atomicLoad(&fit.lo_x), atomicLoad(&fit.lo_y), atomicLoad(&fit.lo_z));
    var hi = vec3<i32>(atomicLoad(&fit.hi_x), atomicLoad(&fit.hi_y), atomicLoad(&fit.hi_z));
    if (lo.x > hi.x) {
        // No particle: a grid of a few cells at the origin.
        lo = vec3<i32>(0);
        hi = vec3<i32>(0);
    }
    var s = 1;
    for (var k = 0; k < 24 && !fits(lo, hi, s); k++) {
        s *= 2;
    }
    if (s > 1) {
        // s / 2 does not fit, s does: the smallest that fits lies in (s / 2, s].
        var below = s / 2;
        for (var k = 0; k < 24 && s - below > 1; k++) {
            let mid = (below + s) / 2;
            if (fits(lo, hi, mid)) {
                s = mid;
            } else {
                below = mid;
            }
        }
    }
    let frame = grid_at(lo, hi, s);
    fit.frame = frame;
    fit.coarsening = u32(s);
    fit.scan_count = frame.num_cells + 1u;
}
