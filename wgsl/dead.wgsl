// The end of every step: the slots released during it (release.wgsl) go back to DeadList in
// slot order, at positions from an exclusive prefix sum of the release marks (scan.wgsl).
#include "common.wgsl"

@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(3) var<storage, read_write> dead_list: array<u32>;
@group(0) @binding(7) var<storage, read_write> counters: Counters;
@group(0) @binding(16) var<storage, read> released: array<u32>;
@group(0) @binding(17) var<storage, read> released_rank: array<u32>;
// Element 0: how many slots were released (the scan's total).
@group(0) @binding(18) var<storage, read> released_total: array<u32>;

@compute @workgroup_size(SIM_WORKGROUP)
fn dead_push(@builtin(global_invocation_id) gid: vec3<u32>,
             @builtin(num_workgroups) nwg: vec3<u32>) {
    let slot = linear_index(gid, nwg);
    if (slot >= u.capacity || released[slot] == 0u) {
        return;
    }
    dead_list[atomicLoad(&counters.dead) + released_rank[slot]] = slot;
}

// One invocation, after dead_push: the pushed slots join the free ones.
@compute @workgroup_size(1)
fn dead_commit() {
    let n = released_total[0];
    atomicAdd(&counters.dead, n);
    atomicAdd(&counters.killed, n);
}
