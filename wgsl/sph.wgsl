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
    var sum = 0.0;
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(pi, y, z);
            for (var j = range.x; j < range.y; j++) {
                let d = pi - sorted[j].position;
                // The self term (j = i, r = 0) is included, as eq. 2 says.
                sum += w_poly6(dot(d, d), u.h2, 1.0);
            }
        }
    }
    sorted[i].density = u.particle_mass * u.poly6 * sum;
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

@compute @workgroup_size(SIM_WORKGROUP)
fn simulate_particle_force(@builtin(global_invocation_id) gid: vec3<u32>,
                           @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    let me = sorted[i];
    let c = cell_coords(me.position);
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    // Sums without the constant factors m, 45/(pi h^6) and mu, applied once at the end.
    var pressure_sum = vec3<f32>(0.0);
    var viscosity_sum = vec3<f32>(0.0);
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
                var r = sqrt(r2);
                var dir = vec3<f32>(select(-1.0, 1.0, i < j), 0.0, 0.0);
                if (r > COINCIDENT * u.h) {
                    dir = d / r;
                } else {
                    r = 0.0;
                }
                // eq. 5: -m (p_i + p_j) / (2 rho_j) grad W_spiky(r_ij)
                pressure_sum -= ((me.pressure + other.pressure) / (2.0 * other.density))
                    * grad_spiky(dir, r, u.h, 1.0);
                // eq. 8: mu m (v_j - v_i) / rho_j lap W_visc(r_ij)
                viscosity_sum += (other.velocity - me.velocity)
                    * (lap_visc(r, u.h, 1.0) / other.density);
            }
        }
    }
    sorted[i].force = u.particle_mass
        * (u.spiky_grad * pressure_sum + (u.viscosity * u.visc_lap) * viscosity_sum);
}
