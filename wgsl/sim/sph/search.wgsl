// The neighbour search both SPH paths share: the uniforms, the StartIndexList and the rows of
// cells around a point or a box. Neighbours are searched in the 27 cells around a particle's
// cell (cell edge = h, or h / cells_per_h with more rows): the rows of cells within reach,
// each cut to what a sphere of radius h can touch.
#include "sim/common.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
// StartIndexList: where each cell starts in the sorted order (num_cells + 1 entries;
// sim/grid/bindings.wgsl).
@group(0) @binding(6) var<storage, read> starts: array<u32>;

// The sorted range of the particles in row (y, z) of the grid that can lie within h of a
// point of the box [lo3, hi3] (world m): empty when the row's y-z extent is h or more away,
// otherwise only the cells the box grown by h cuts in x. StartIndexList is dense (see
// sim/grid/bindings.wgsl), so the cells x0..x1 are the range starts[x0] .. starts[x1 + 1]. For a box that is
// a point this is exactly the search of one particle; a bigger box gives a superset, in the
// same order.
fn row_range(lo3: vec3<f32>, hi3: vec3<f32>, y: i32, z: i32) -> vec2<u32> {
    let lo = u.grid_origin.yz + vec2<f32>(f32(y + u.grid_lo.y), f32(z + u.grid_lo.z))
        * u.cell_size;
    let gap = max(max(lo - hi3.yz, lo3.yz - (lo + u.cell_size)), vec2<f32>(0.0));
    let d2 = dot(gap, gap);
    if (d2 >= u.h2) {
        return vec2<u32>(0u, 0u);
    }
    let w = sqrt(u.h2 - d2);
    let last = i32(u.grid_dims.x) - 1;
    let x0 = clamp(i32(floor((lo3.x - w - u.grid_origin.x) / u.cell_size)) - u.grid_lo.x, 0,
                   last);
    let x1 = clamp(i32(floor((hi3.x + w - u.grid_origin.x) / u.cell_size)) - u.grid_lo.x, 0,
                   last);
    let base = u.grid_dims.x * (u32(y) + u.grid_dims.y * u32(z));
    return vec2<u32>(starts[base + u32(x0)], starts[base + u32(x1) + 1u]);
}
