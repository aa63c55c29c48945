// Stages 7 and 8 of the seed, one invocation a particle of ParticlePoolSorted (grid order):
// the force (simulate_particle_force: pressure, eq. 5, and viscosity, eq. 8) and the heat
// mixing over the 27 cells around the particle's own, then at once its integration and the copy back to its slot in
// ParticlePool (simulate_particle, sim/integrate.wgsl).
#include "sim/sph/search.wgsl"
#include "sim/sph/pairs.wgsl"

// DispatchArgs over the particles in the grid (count = Counters.grid).
@group(0) @binding(8) var<storage, read> args: DispatchArgs;

@compute @workgroup_size(SIM_WORKGROUP)
fn force_and_integrate(@builtin(global_invocation_id) gid: vec3<u32>,
                       @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_index(gid, nwg);
    if (i >= args.count) {
        return;
    }
    let me = force_input(i);
    let c = cell_coords(me.position);
    let dims = vec3<i32>(u.grid_dims);
    let reach = i32(u.cell_reach);
    var sums = no_terms();
    for (var z = max(c.z - reach, 0); z <= min(c.z + reach, dims.z - 1); z++) {
        for (var y = max(c.y - reach, 0); y <= min(c.y + reach, dims.y - 1); y++) {
            let range = row_range(me.position, me.position, y, z);
            for (var j = range.x; j < range.y; j++) {
                let other = force_input(j);
                let d = me.position - other.position;
                let r2 = dot(d, d);
                if (j != i && r2 < u.h2) {
                    sums = add_terms(sums, pair_terms(i, me, j, other, d, r2));
                }
            }
        }
    }
    finish(i, me, sums);
}
