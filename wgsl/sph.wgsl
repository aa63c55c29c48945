// Stages 5 to 7 of the seed, over ParticlePoolSorted (grid order, for memory locality):
// simulate_particle_density (eq. 2), simulate_particle_pressure (eq. 6) and
// simulate_particle_force (eqs. 5 and 8). Neighbours are searched in the 27 cells around a
// particle's cell (cell edge = h): the rows of cells within reach, each cut to what a sphere
// of radius h can touch.
#include "common.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(2) var<storage, read_write> sorted: array<Particle>;
@group(0) @binding(6) var<storage, read> cells: array<vec2<u32>>;
@group(0) @binding(8) var<storage, read> args: DispatchArgs;
// The neighbour list the density pass writes and the force pass reads (when FLAG_NEIGHBOUR_LIST
// is set): for sorted particle i, neighbour_count[i] sorted indices j != i with r_ij < h at
// neighbours[i * (NEIGHBOURS_MAX + 1) ..], in the order the grid search meets them; the last
// slot is a spare the branch-free writes dump non-neighbours into. A count above
// NEIGHBOURS_MAX means they did not fit: the force pass searches the grid again for i.
@group(0) @binding(19) var<storage, read_write> neighbours: array<u32>;
@group(0) @binding(20) var<storage, read_write> neighbour_count: array<u32>;

// Slots per particle in the neighbour list (pywgsmoke.layout.NEIGHBOURS_MAX). About 11
// particles lie within h at rest density; compressed smoke holds more, and overflows to the
// grid search.
const NEIGHBOURS_MAX: u32 = 24u;

// Below this distance (as a fraction of h) two particles count as coincident: r_ij/|r_ij| is
// undefined there, so the pair is pushed apart along x, in opposite directions for the two
// partners (momentum stays conserved).
const COINCIDENT: f32 = 1e-5;

// The sorted range of the particles in row (y, z) of the grid that can lie within h of p:
// empty when the row's y-z extent is h or more away, otherwise only the cells the sphere of
// radius h around p cuts in x. StartIndexList is dense (see grid.wgsl), so the cells x0..x1
// are the range cells[x0].x .. cells[x1].y.
fn row_range(p: vec3<f32>, y: i32, z: i32) -> vec2<u32> {
    let lo = u.domain_min.yz + vec2<f32>(f32(y), f32(z)) * u.cell_size;
    let gap = max(max(lo - p.yz, p.yz - (lo + u.cell_size)), vec2<f32>(0.0));
    let d2 = dot(gap, gap);
    if (d2 >= u.h2) {
        return vec2<u32>(0u, 0u);
    }
    let w = sqrt(u.h2 - d2);
    let last = i32(u.grid_dims.x) - 1;
    let x0 = clamp(i32(floor((p.x - w - u.domain_min.x) / u.cell_size)), 0, last);
    let x1 = clamp(i32(floor((p.x + w - u.domain_min.x) / u.cell_size)), 0, last);
    let base = u.grid_dims.x * (u32(y) + u.grid_dims.y * u32(z));
    return vec2<u32>(cells[base + u32(x0)].x, cells[base + u32(x1)].y);
}

@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_density(@builtin(global_invocation_id) gid: vec3<u32>,
                             @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    let pi = sorted[i].position;
    let c = cell_coords(pi);
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    let listed = (u.flags & FLAG_NEIGHBOUR_LIST) != 0u;
    let first = i * (NEIGHBOURS_MAX + 1u);
    var count = 0u;
    var sum = 0.0;
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(pi, y, z);
            for (var j = range.x; j < range.y; j++) {
                let d = pi - sorted[j].position;
                let r2 = dot(d, d);
                // The self term (j = i, r = 0) is included, as eq. 2 says.
                sum += w_poly6(r2, u.h2, 1.0);
                // Branch free: every candidate is stored, at the next free slot, or over the
                // spare slot NEIGHBOURS_MAX when it is no neighbour or the list is full.
                if (listed) {
                    let near = r2 < u.h2 && j != i;
                    let slot = select(NEIGHBOURS_MAX, min(count, NEIGHBOURS_MAX), near);
                    neighbours[first + slot] = j;
                    count += select(0u, 1u, near);
                }
            }
        }
    }
    sorted[i].density = u.particle_mass * u.poly6 * sum;
    if (listed) {
        neighbour_count[i] = count;
    }
}

@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_pressure(@builtin(global_invocation_id) gid: vec3<u32>,
                              @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    var p = u.stiffness * (sorted[i].density - u.rest_density);
    if ((u.flags & FLAG_CLAMP_PRESSURE) != 0u) {
        p = max(p, 0.0);
    }
    sorted[i].pressure = p;
}

// The pressure and viscosity terms of one pair (i, j) with r_ij < h, without the constant
// factors m, 45/(pi h^6) and mu, which the caller applies once.
struct PairTerms {
    pressure: vec3<f32>,
    viscosity: vec3<f32>,
}

fn pair_terms(i: u32, me: Particle, j: u32, other: Particle, d: vec3<f32>, r2: f32) -> PairTerms {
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
    let me = sorted[i];
    var pressure_sum = vec3<f32>(0.0);
    var viscosity_sum = vec3<f32>(0.0);
    var count = NEIGHBOURS_MAX + 1u;
    if ((u.flags & FLAG_NEIGHBOUR_LIST) != 0u) {
        count = neighbour_count[i];
    }
    if (count <= NEIGHBOURS_MAX) {
        // The density pass listed exactly the pairs within h, in the grid search's order: the
        // same sums as below, over about a fifth of the pairs.
        let first = i * (NEIGHBOURS_MAX + 1u);
        for (var n = 0u; n < count; n++) {
            let j = neighbours[first + n];
            let other = sorted[j];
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
                let range = row_range(me.position, y, z);
                for (var j = range.x; j < range.y; j++) {
                    let other = sorted[j];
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
    sorted[i].force = u.particle_mass
        * (u.spiky_grad * pressure_sum + (u.viscosity * u.visc_lap) * viscosity_sum);
}
