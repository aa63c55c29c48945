// Stages 5 to 7 of the seed, over ParticlePoolSorted (grid order, for memory locality):
// simulate_particle_density (eq. 2), simulate_particle_pressure (eq. 6) and
// simulate_particle_force (eqs. 5 and 8). Neighbours are searched in the 27 cells around a
// particle's cell (cell edge = h).
#include "common.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(2) var<storage, read_write> sorted: array<Particle>;
@group(0) @binding(6) var<storage, read> cells: array<vec2<u32>>;
@group(0) @binding(8) var<storage, read> args: DispatchArgs;

// Below this distance (as a fraction of h) two particles count as coincident: r_ij/|r_ij| is
// undefined there, so the pair is pushed apart along x, in opposite directions for the two
// partners (momentum stays conserved).
const COINCIDENT: f32 = 1e-5;

// The sorted range of the cells x-1..x+1 in row (y, z). Cells adjacent in x have adjacent
// indices, so their particles are adjacent in the sorted GridList: one range instead of three
// (9 loops a particle instead of 27). lo >= hi means the row is empty.
fn row_range(x: i32, y: i32, z: i32) -> vec2<u32> {
    let x0 = max(x - 1, 0);
    let x1 = min(x + 1, i32(u.grid_dims.x) - 1);
    let base = u.grid_dims.x * (u32(y) + u.grid_dims.y * u32(z));
    var lo = INVALID;
    var hi = 0u;
    for (var cx = x0; cx <= x1; cx++) {
        let r = cells[base + u32(cx)];
        if (r.y > r.x) {
            lo = min(lo, r.x);
            hi = max(hi, r.y);
        }
    }
    return vec2<u32>(lo, hi);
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
    var sum = 0.0;
    for (var z = max(c.z - 1, 0); z <= min(c.z + 1, dims.z - 1); z++) {
        for (var y = max(c.y - 1, 0); y <= min(c.y + 1, dims.y - 1); y++) {
            let range = row_range(c.x, y, z);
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
    // Sums without the constant factors m, 45/(pi h^6) and mu, applied once at the end.
    var pressure_sum = vec3<f32>(0.0);
    var viscosity_sum = vec3<f32>(0.0);
    for (var z = max(c.z - 1, 0); z <= min(c.z + 1, dims.z - 1); z++) {
        for (var y = max(c.y - 1, 0); y <= min(c.y + 1, dims.y - 1); y++) {
            let range = row_range(c.x, y, z);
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
