// Exclusive prefix sum of u32, for the counting-sort grid build. One level scans blocks of
// SCAN_BLOCK elements and writes each block's total to `sums`; pywgsmoke/gpu/scan.py scans `sums`
// the same way, level by level, then adds each block's scanned total back (scan_add).
//
// Each invocation scans SCAN_PER_THREAD consecutive elements in registers, one invocation
// scans the SCAN_THREADS partial totals, and a last sweep adds them: two barriers a block.
// A tree scan (Blelloch) needs eighteen, and CPU drivers such as llvmpipe pay for every
// barrier with a switch through all the workgroup's invocations (measured: 7x slower).

#include "gen/scan.wgsl"

const SCAN_THREADS: u32 = 64u;
const SCAN_PER_THREAD: u32 = SCAN_BLOCK / SCAN_THREADS;

struct ScanLevel {
    n: u32,        // elements at this level
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<storage, read> scan_in: array<u32>;
@group(0) @binding(1) var<storage, read_write> scan_out: array<u32>;
@group(0) @binding(2) var<storage, read_write> sums: array<u32>;
@group(0) @binding(3) var<uniform> level: ScanLevel;

var<workgroup> partial: array<u32, SCAN_THREADS>;

@compute @workgroup_size(SCAN_THREADS)
fn scan_blocks(@builtin(workgroup_id) wid: vec3<u32>,
               @builtin(local_invocation_index) lid: u32) {
    let first = wid.x * SCAN_BLOCK + lid * SCAN_PER_THREAD;
    var run = 0u;
    var local: array<u32, SCAN_PER_THREAD>;
    for (var k = 0u; k < SCAN_PER_THREAD; k++) {
        let at = first + k;
        let value = select(0u, scan_in[min(at, level.n - 1u)], at < level.n);
        local[k] = run;
        run += value;
    }
    partial[lid] = run;
    workgroupBarrier();
    if (lid == 0u) {
        var total = 0u;
        for (var t = 0u; t < SCAN_THREADS; t++) {
            let v = partial[t];
            partial[t] = total;
            total += v;
        }
        sums[wid.x] = total;
    }
    workgroupBarrier();
    let offset = partial[lid];
    for (var k = 0u; k < SCAN_PER_THREAD; k++) {
        let at = first + k;
        if (at < level.n) {
            scan_out[at] = local[k] + offset;
        }
    }
}

// The plan of a scan over the first n elements, n read on the GPU (PrefixScan.count_from):
// each level's length into `plan_levels` (copied into the levels' uniforms after) and its
// workgroups into `plan_args`, the indirect dispatch of both its passes. The first level holds
// n on entry and the number of levels the scan was made with in its first pad.
@group(0) @binding(4) var<storage, read_write> plan_levels: array<ScanLevel>;
@group(0) @binding(5) var<storage, read_write> plan_args: array<u32>;

@compute @workgroup_size(1)
fn scan_plan() {
    let depth = plan_levels[0]._pad0;
    var n = max(plan_levels[0].n, 1u);
    for (var k = 0u; k < depth; k++) {
        plan_levels[k].n = n;
        let groups = max((n + SCAN_BLOCK - 1u) / SCAN_BLOCK, 1u);
        plan_args[3u * k] = groups;
        plan_args[3u * k + 1u] = 1u;
        plan_args[3u * k + 2u] = 1u;
        n = groups;
    }
}

// Adds the scanned total of all earlier blocks (sums, after its own scan) to a block.
@compute @workgroup_size(SCAN_THREADS)
fn scan_add(@builtin(workgroup_id) wid: vec3<u32>,
            @builtin(local_invocation_index) lid: u32) {
    let add = sums[wid.x];
    let first = wid.x * SCAN_BLOCK + lid * SCAN_PER_THREAD;
    for (var k = 0u; k < SCAN_PER_THREAD; k++) {
        let at = first + k;
        if (at < level.n) {
            scan_out[at] += add;
        }
    }
}
