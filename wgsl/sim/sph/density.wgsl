// Stages 5 and 6 of the seed, simulate_particle_density (eq. 2) and
// simulate_particle_pressure (eq. 6), one invocation a particle of ParticlePoolSorted (grid
// order): the density sums the 27 cells around the particle's own, the pressure follows from
// the density alone, so both are written together.
#include "sim/sph/search.wgsl"

// ParticlePoolSorted: the candidates' positions are read, the particle's own density and
// pressure written (no invocation reads those here).
@group(0) @binding(2) var<storage, read_write> sorted: array<SortedParticle>;
// DispatchArgs over the particles in the grid (count = Counters.grid).
@group(0) @binding(8) var<storage, read> args: DispatchArgs;

@compute @workgroup_size(SIM_WORKGROUP)
fn density(@builtin(global_invocation_id) gid: vec3<u32>,
           @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    let p = sorted[i].position;
    let c = cell_coords(p);
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    var sum = 0.0;
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(p, p, y, z);
            for (var j = range.x; j < range.y; j++) {
                // The self term j = i is included (eq. 2); beyond h the kernel is 0.
                let q = sorted[j].position;
                let dx = p.x - q.x;
                let dy = p.y - q.y;
                let dz = p.z - q.z;
                sum += w_poly6(dx * dx + dy * dy + dz * dz, u.h2, 1.0);
            }
        }
    }
    let rho = u.particle_mass * u.poly6 * sum;
    sorted[i].density = rho;
    sorted[i].pressure = pressure_of(rho);
}
