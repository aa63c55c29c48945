// Stages 5 to 7 of the seed, over ParticlePoolSorted (grid order, for memory locality):
// simulate_particle_density (eq. 2), simulate_particle_pressure (eq. 6) and
// simulate_particle_force (eqs. 5 and 8). Neighbours are searched in the 27 cells around a
// particle's cell (cell edge = h): the rows of cells within reach, each cut to what a sphere
// of radius h can touch.
#include "common.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
// ParticlePoolSorted seen as three vec4 a particle, particle.wgsl's fields in order:
// (position, density), (velocity, pressure), (force, lifetime); tests/test_layout.py checks
// the offsets. One load brings two fields: on llvmpipe every load of another invocation's
// data is a loop over the SIMD lanes, and the field-by-field loads of a Particle were four.
@group(0) @binding(2) var<storage, read_write> sorted: array<vec4<f32>>;
// StartIndexList: where each cell starts in the sorted order (num_cells + 1 entries; grid.wgsl).
@group(0) @binding(6) var<storage, read> starts: array<u32>;
@group(0) @binding(8) var<storage, read> args: DispatchArgs;
// The neighbour list the density pass writes and the force pass reads (when NEIGHBOUR_LIST is
// set). For sorted particle i, neighbour_count[i] neighbours j != i with r_ij < h, stored
// as entries (first, bits) at neighbours[i * NEIGHBOUR_ENTRIES ..]: bit b of `bits` stands for
// sorted particle first + b. Entries follow the grid search's order (rows, then j ascending),
// so the force pass meets the pairs in the order the search would. LIST_OVERFLOW in
// neighbour_count means they did not fit: the force pass searches the grid again for i.
// Bit masks instead of one index per neighbour: the density pass stores once per row, not
// once per candidate.
@group(0) @binding(19) var<storage, read_write> neighbours: array<vec2<u32>>;
@group(0) @binding(20) var<storage, read_write> neighbour_count: array<u32>;
// The density groups (grid.wgsl: grid_order_copy): the sorted index of each group's first
// particle, group_args.count of them.
@group(0) @binding(21) var<storage, read> groups: array<u32>;
@group(0) @binding(22) var<storage, read> group_args: DispatchArgs;

// Slots per particle in the neighbour list (pywgsmoke.layout.NEIGHBOUR_ENTRIES): a row of
// cells within reach gives one entry per 32 candidates that hold a neighbour, and with one
// cell per h a particle sees 9 rows. The last slot is a spare that the branch-free writes dump
// into, so NEIGHBOUR_ENTRIES - 1 entries fit.
const NEIGHBOUR_ENTRIES: u32 = 12u;
const LIST_OVERFLOW: u32 = 0xffffffffu;

// Below this distance (as a fraction of h) two particles count as coincident: r_ij/|r_ij| is
// undefined there, so the pair is pushed apart along x, in opposite directions for the two
// partners (momentum stays conserved).
const COINCIDENT: f32 = 1e-5;

// The sorted range of the particles in row (y, z) of the grid that can lie within h of a
// point of the box [lo3, hi3] (world m): empty when the row's y-z extent is h or more away,
// otherwise only the cells the box grown by h cuts in x. StartIndexList is dense (see
// grid.wgsl), so the cells x0..x1 are the range starts[x0] .. starts[x1 + 1]. For a box that is
// a point this is exactly the search of one particle; a bigger box gives a superset, in the
// same order.
fn row_range(lo3: vec3<f32>, hi3: vec3<f32>, y: i32, z: i32) -> vec2<u32> {
    let lo = u.domain_min.yz + vec2<f32>(f32(y), f32(z)) * u.cell_size;
    let gap = max(max(lo - hi3.yz, lo3.yz - (lo + u.cell_size)), vec2<f32>(0.0));
    let d2 = dot(gap, gap);
    if (d2 >= u.h2) {
        return vec2<u32>(0u, 0u);
    }
    let w = sqrt(u.h2 - d2);
    let last = i32(u.grid_dims.x) - 1;
    let x0 = clamp(i32(floor((lo3.x - w - u.domain_min.x) / u.cell_size)), 0, last);
    let x1 = clamp(i32(floor((hi3.x + w - u.domain_min.x) / u.cell_size)), 0, last);
    let base = u.grid_dims.x * (u32(y) + u.grid_dims.y * u32(z));
    return vec2<u32>(starts[base + u32(x0)], starts[base + u32(x1) + 1u]);
}

// Write one window of particle i's neighbour list and return how many entries it has now. The
// write happens whether the window holds a neighbour or not (at the next free slot, which the
// next window then overwrites; at the spare slot when the list is full or the lane is not a
// particle): on llvmpipe a store under a data-dependent condition costs a mispredicted branch
// per SIMD lane, a plain one does not. Entries past the spare are only counted: the force pass
// then searches the grid.
fn list_entry(i: u32, entries: u32, first: u32, bits: u32, valid: bool) -> u32 {
    let slot = select(NEIGHBOUR_ENTRIES - 1u, min(entries, NEIGHBOUR_ENTRIES - 1u), valid);
    neighbours[i * NEIGHBOUR_ENTRIES + slot] = vec2<u32>(first, bits);
    return entries + select(0u, 1u, bits != 0u);
}

// The neighbour bits of one window of candidates [first, first + 32) for the group's four
// lanes, self bits cleared, into the lists; returns the entry counts.
fn list_window(ids: vec4<u32>, valid: vec4<bool>, first: u32, bits_in: vec4<u32>,
               entries_in: vec4<u32>) -> vec4<u32> {
    let rel = ids - vec4<u32>(first);  // wraps past 32 for ids before the window
    let self_bit = select(vec4<u32>(0u), vec4<u32>(1u) << (rel & vec4<u32>(31u)),
                          rel < vec4<u32>(32u));
    let bits = select(vec4<u32>(0u), bits_in & ~self_bit, valid);
    var entries = entries_in;
    entries.x = list_entry(ids.x, entries.x, first, bits.x, valid.x);
    entries.y = list_entry(ids.y, entries.y, first, bits.y, valid.y);
    entries.z = list_entry(ids.z, entries.z, first, bits.z, valid.z);
    entries.w = list_entry(ids.w, entries.w, first, bits.w, valid.w);
    return entries;
}

// Density (eq. 2) for a group of up to GROUP_SIZE = 4 particles of one cell, one per vec4
// lane: every candidate position is loaded once for the four, which is what the neighbour
// search costs (on llvmpipe a load of another invocation's data is a loop over the SIMD lanes).
// The rows searched cover the group's bounding box grown by h, a superset of each particle's
// own search in the same order; the candidates beyond h add exactly 0, so every sum is the
// one the particle's own search gives, to the bit.
@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_density(@builtin(global_invocation_id) gid: vec3<u32>,
                             @builtin(num_workgroups) nwg: vec3<u32>) {
    let g = linear_index(gid, nwg);
    if (g >= group_args.count) {
        return;
    }
    let first = groups[g];
    let p0 = sorted[3u * first].xyz;
    let c = cell_coords(p0);
    let size = min(starts[cell_index(c) + 1u] - first, GROUP_SIZE);
    // Lanes past the group's end repeat its last particle; their results are dropped.
    let ids = min(vec4<u32>(first) + vec4<u32>(0u, 1u, 2u, 3u), vec4<u32>(first + size - 1u));
    let valid = vec4<u32>(0u, 1u, 2u, 3u) < vec4<u32>(size);
    let p1 = sorted[3u * ids.y].xyz;
    let p2 = sorted[3u * ids.z].xyz;
    let p3 = sorted[3u * ids.w].xyz;
    let px = vec4<f32>(p0.x, p1.x, p2.x, p3.x);
    let py = vec4<f32>(p0.y, p1.y, p2.y, p3.y);
    let pz = vec4<f32>(p0.z, p1.z, p2.z, p3.z);
    let lo3 = min(min(p0, p1), min(p2, p3));
    let hi3 = max(max(p0, p1), max(p2, p3));
    let h2 = vec4<f32>(u.h2);
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    let listed = NEIGHBOUR_LIST;
    var sum = vec4<f32>(0.0);
    var entries = vec4<u32>(0u);
    var listed_count = vec4<u32>(0u);
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(lo3, hi3, y, z);
            // Windows of 32 candidates, one neighbour bit each. (On llvmpipe an `if` runs its
            // body under a lane mask whatever the condition: the list stores sit outside the
            // candidate loop so that they run once a window, not once a candidate.)
            for (var window = range.x; window < range.y; window += 32u) {
                var bits = vec4<u32>(0u);
                for (var j = window; j < min(window + 32u, range.y); j++) {
                    let q = sorted[3u * j].xyz;
                    let dx = px - q.x;
                    let dy = py - q.y;
                    let dz = pz - q.z;
                    // Written out as w_poly6(dot(d, d), h2, 1) is for one particle (the same
                    // operations, so the same rounding); the self term j = i is included
                    // (eq. 2).
                    let r2 = dx * dx + dy * dy + dz * dz;
                    let d = max(h2 - r2, vec4<f32>(0.0));
                    sum += d * d * d;
                    bits |= select(vec4<u32>(0u), vec4<u32>(1u << (j - window)), r2 < h2);
                }
                if (listed) {
                    entries = list_window(ids, valid, window, bits, entries);
                    listed_count += countOneBits(bits);
                }
            }
        }
    }
    let rho = u.particle_mass * u.poly6 * sum;
    // Each particle counted itself once in its own cell's row (the self bit is not stored).
    let count = select(listed_count - vec4<u32>(1u), vec4<u32>(LIST_OVERFLOW),
                       entries > vec4<u32>(NEIGHBOUR_ENTRIES - 1u));
    sorted[3u * ids.x].w = rho.x;
    if (listed) {
        neighbour_count[ids.x] = count.x;
    }
    if (valid.y) {
        sorted[3u * ids.y].w = rho.y;
        if (listed) { neighbour_count[ids.y] = count.y; }
    }
    if (valid.z) {
        sorted[3u * ids.z].w = rho.z;
        if (listed) { neighbour_count[ids.z] = count.z; }
    }
    if (valid.w) {
        sorted[3u * ids.w].w = rho.w;
        if (listed) { neighbour_count[ids.w] = count.w; }
    }
}

@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_pressure(@builtin(global_invocation_id) gid: vec3<u32>,
                              @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    var p = u.stiffness * (sorted[3u * i].w - u.rest_density);
    if (CLAMP_PRESSURE) {
        p = max(p, 0.0);
    }
    sorted[3u * i + 1u].w = p;
}

// What the force pass reads of a particle: (position, density) and (velocity, pressure).
struct ForceInput {
    position: vec3<f32>,
    density: f32,
    velocity: vec3<f32>,
    pressure: f32,
}

fn force_input(j: u32) -> ForceInput {
    let a = sorted[3u * j];
    let b = sorted[3u * j + 1u];
    return ForceInput(a.xyz, a.w, b.xyz, b.w);
}

// The pressure and viscosity terms of one pair (i, j) with r_ij < h, without the constant
// factors m, 45/(pi h^6) and mu, which the caller applies once.
struct PairTerms {
    pressure: vec3<f32>,
    viscosity: vec3<f32>,
}

fn pair_terms(i: u32, me: ForceInput, j: u32, other: ForceInput, d: vec3<f32>,
              r2: f32) -> PairTerms {
    var r = sqrt(r2);
    var dir = vec3<f32>(select(-1.0, 1.0, i < j), 0.0, 0.0);
    if (r > COINCIDENT * u.h) {
        dir = d / r;
    } else {
        r = 0.0;
    }
    // eq. 5: -m (p_i + p_j) / (2 rho_j) grad W_spiky(r_ij)
    let pressure = -((me.pressure + other.pressure) / (2.0 * other.density))
        * grad_spiky(dir, r, u.h, 1.0);
    // eq. 8: mu m (v_j - v_i) / rho_j lap W_visc(r_ij)
    let viscosity = (other.velocity - me.velocity) * (lap_visc(r, u.h, 1.0) / other.density);
    return PairTerms(pressure, viscosity);
}

@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_force(@builtin(global_invocation_id) gid: vec3<u32>,
                           @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    let me = force_input(i);
    var pressure_sum = vec3<f32>(0.0);
    var viscosity_sum = vec3<f32>(0.0);
    var count = LIST_OVERFLOW;
    if (NEIGHBOUR_LIST) {
        count = neighbour_count[i];
    }
    if (count != LIST_OVERFLOW) {
        // The density pass listed exactly the pairs within h, in the grid search's order: the
        // same sums as below, over about a fifth of the pairs.
        let base = i * NEIGHBOUR_ENTRIES;
        var entry = 0u;
        var window = 0u;
        var bits = 0u;
        for (var n = 0u; n < count; n++) {
            // The next entry is loaded every time and used when the last one is spent (a
            // load under a data-dependent condition is slower on llvmpipe, see list_entry).
            let e = neighbours[base + min(entry, NEIGHBOUR_ENTRIES - 1u)];
            let refill = bits == 0u;
            window = select(window, e.x, refill);
            bits = select(bits, e.y, refill);
            entry += select(0u, 1u, refill);
            let j = window + firstTrailingBit(bits);
            bits &= bits - 1u;
            let other = force_input(j);
            let d = me.position - other.position;
            let t = pair_terms(i, me, j, other, d, dot(d, d));
            pressure_sum += t.pressure;
            viscosity_sum += t.viscosity;
        }
    } else {
        let c = cell_coords(me.position);
        let dims = vec3<i32>(u.grid_dims);
        let reach = i32(u.cell_reach);
        for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
            for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
                let range = row_range(me.position, me.position, y, z);
                for (var j = range.x; j < range.y; j++) {
                    let other = force_input(j);
                    let d = me.position - other.position;
                    let r2 = dot(d, d);
                    if (j == i || r2 >= u.h2) {
                        continue;
                    }
                    let t = pair_terms(i, me, j, other, d, r2);
                    pressure_sum += t.pressure;
                    viscosity_sum += t.viscosity;
                }
            }
        }
    }
    let force = u.particle_mass
        * (u.spiky_grad * pressure_sum + (u.viscosity * u.visc_lap) * viscosity_sum);
    sorted[3u * i + 2u] = vec4<f32>(force, sorted[3u * i + 2u].w);
}
