// The smoke volume: a coarse grid over the box (plus the largest sprite radius) of the smoke's
// extinction, and per cell the fraction of the sky's light that reaches it through the smoke.
// splat: every living particle adds its extinction to the 8 cells around it (trilinear
// weights), in fixed point with atomicAdd; sat_x, sat_z: each horizontal layer's summed-area
// table of those sums; resolve: per cell, the optical depth up a 45-degree cone toward the
// sky (the layer above at height k averaged over the square of half-width k, four lookups in
// its table), into the rgba16float 3D texture (r = sky visibility 0..1, g = extinction 1/m)
// that the slices, the opaque scene and the in-scattering sample with a linear filter. A cone
// averages smoothly where a few discrete directions drew sharp triangles of shadow on the
// walls under smoke that the box's walls end abruptly.
//
// A particle carries the same extinction as its sprites (sprite.wgsl): its optical depth at
// the centre times the part of its disc the falloff covers times the disc's area, spread over
// the cell's volume. The tables sum u32 fixed point, so their differences are exact.
#include "sim/particle.wgsl"
#include "render/frame.wgsl"
#include "render/sprite.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
// What this shader branches on: the frame block's storage view (render/frame.wgsl).
@group(0) @binding(15) var<storage, read> switches: Frame;
@group(0) @binding(1) var<storage, read> particles: array<Particle>;
@group(0) @binding(2) var<storage, read_write> cells: array<atomic<u32>>;
@group(0) @binding(3) var<storage, read> cell_sums: array<u32>;
@group(0) @binding(4) var volume_out: texture_storage_3d<rgba16float, write>;
@group(0) @binding(5) var<storage, read_write> table: array<u32>;

// Fixed point of the cells: extinction (1/m) times CELL_SCALE, as u32. A newborn default
// particle adds about 10 000 to its cell: u32 holds 4 10^5 of them in one cell.
const CELL_SCALE: f32 = 1024.0;
const PI: f32 = 3.14159265;
fn dims() -> vec3<i32> {
    return vec3<i32>(frame.volume_dims);
}

fn cell_index(c: vec3<i32>) -> u32 {
    let d = dims();
    return u32(c.x + d.x * (c.y + d.y * c.z));
}

fn inside(c: vec3<i32>) -> bool {
    return all(c >= vec3<i32>(0)) && all(c < dims());
}

@compute @workgroup_size(256)
fn splat(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = gid.x;
    if (slot >= frame.capacity) {
        return;
    }
    let p = particles[slot];
    if (!(p.lifetime > 0.0)) {
        return;
    }
    let growth = sprite_growth(frame, p);
    var tau = -log(max(1.0 - frame.sprite_alpha, 1e-6));
    if (has_flag(switches, FLAG_UNIFIED_EXTINCTION)) {
        tau = frame.extinction;
    }
    tau = tau * sprite_amount(frame, switches, p, growth) * particle_look(frame, switches, p).extinction;
    let radius = frame.sprite_radius * growth;
    let cell = frame.volume_cell;
    // Extinction (1/m) the whole particle adds to one cell's volume.
    let sigma = tau * frame.falloff_cover * PI * radius * radius / (cell * cell * cell);
    let g = (p.position - frame.volume_min) / cell - 0.5;  // cell-centred coordinates
    let base = vec3<i32>(floor(g));
    let f = g - floor(g);
    for (var corner = 0; corner < 8; corner = corner + 1) {
        let o = vec3<i32>(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
        let c = base + o;
        if (inside(c)) {
            let w = select(1.0 - f, f, vec3<bool>(o == vec3<i32>(1)));
            let units = sigma * w.x * w.y * w.z * CELL_SCALE;
            atomicAdd(&cells[cell_index(c)], u32(units + 0.5));
        }
    }
}

// Running sums along x of each row of cells (one invocation per row y, z).
@compute @workgroup_size(64)
fn sat_x(@builtin(global_invocation_id) gid: vec3<u32>) {
    let d = dims();
    let row = i32(gid.x);
    if (row >= d.y * d.z) {
        return;
    }
    var sum = 0u;
    for (var x = 0; x < d.x; x = x + 1) {
        let i = cell_index(vec3<i32>(x, row % d.y, row / d.y));
        sum = sum + cell_sums[i];
        table[i] = sum;
    }
}

// Running sums of those along z (one invocation per column y, x): table(x, y, z) is then the
// sum of the cells of layer y with x' <= x and z' <= z.
@compute @workgroup_size(64)
fn sat_z(@builtin(global_invocation_id) gid: vec3<u32>) {
    let d = dims();
    let column = i32(gid.x);
    if (column >= d.x * d.y) {
        return;
    }
    var sum = 0u;
    for (var z = 0; z < d.z; z = z + 1) {
        let i = cell_index(vec3<i32>(column % d.x, column / d.x, z));
        sum = sum + table[i];
        table[i] = sum;
    }
}

fn table_at(x: i32, y: i32, z: i32) -> u32 {
    if (x < 0 || z < 0) {
        return 0u;
    }
    let d = dims();
    return table[cell_index(vec3<i32>(min(x, d.x - 1), y, min(z, d.z - 1)))];
}

// Sum of layer y's cells over x0..x1, z0..z1 (inclusive; parts outside the grid count as 0).
fn layer_sum(y: i32, x0: i32, x1: i32, z0: i32, z1: i32) -> u32 {
    return table_at(x1, y, z1) - table_at(x0 - 1, y, z1) - table_at(x1, y, z0 - 1)
        + table_at(x0 - 1, y, z0 - 1);
}

@compute @workgroup_size(4, 4, 4)
fn resolve(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = vec3<i32>(gid);
    let d = dims();
    if (!inside(c)) {
        return;
    }
    let cell = frame.volume_cell;
    let sigma = f32(cell_sums[cell_index(c)]) / CELL_SCALE;
    var tau = 0.5 * sigma * cell;
    for (var y = c.y + 1; y < d.y; y = y + 1) {
        let k = y - c.y;
        let sum = layer_sum(y, c.x - k, c.x + k, c.z - k, c.z + k);
        let area = f32((2 * k + 1) * (2 * k + 1));
        tau = tau + f32(sum) / (CELL_SCALE * area) * cell;
    }
    textureStore(volume_out, c, vec4<f32>(exp(-tau), sigma, 0.0, 1.0));
}
