// Exclusive prefix sum of u32 (Blelloch 1990), for the counting-sort grid build. One level
// scans blocks of SCAN_BLOCK elements in workgroup memory and writes each block's total to
// `sums`; pywgsmoke/scan.py scans `sums` the same way, level by level, then adds each block's
// scanned total back (scan_add).

const SCAN_BLOCK: u32 = 512u;
const SCAN_THREADS: u32 = 256u;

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

var<workgroup> tile: array<u32, SCAN_BLOCK>;

@compute @workgroup_size(SCAN_THREADS)
fn scan_blocks(@builtin(workgroup_id) wid: vec3<u32>,
               @builtin(local_invocation_index) lid: u32) {
    let base = wid.x * SCAN_BLOCK;
    let a = base + 2u * lid;
    tile[2u * lid] = select(0u, scan_in[a], a < level.n);
    tile[2u * lid + 1u] = select(0u, scan_in[a + 1u], a + 1u < level.n);

    // Up-sweep: partial sums in a balanced tree. Every loop bound is uniform, so every
    // barrier is reached by the whole workgroup.
    var offset = 1u;
    for (var d = SCAN_BLOCK / 2u; d > 0u; d >>= 1u) {
        workgroupBarrier();
        if (lid < d) {
            let ai = offset * (2u * lid + 1u) - 1u;
            let bi = offset * (2u * lid + 2u) - 1u;
            tile[bi] += tile[ai];
        }
        offset <<= 1u;
    }
    workgroupBarrier();
    if (lid == 0u) {
        sums[wid.x] = tile[SCAN_BLOCK - 1u];
        tile[SCAN_BLOCK - 1u] = 0u;
    }
    // Down-sweep: turns the tree into the exclusive scan.
    for (var d = 1u; d < SCAN_BLOCK; d <<= 1u) {
        offset >>= 1u;
        workgroupBarrier();
        if (lid < d) {
            let ai = offset * (2u * lid + 1u) - 1u;
            let bi = offset * (2u * lid + 2u) - 1u;
            let t = tile[ai];
            tile[ai] = tile[bi];
            tile[bi] += t;
        }
    }
    workgroupBarrier();
    if (a < level.n) {
        scan_out[a] = tile[2u * lid];
    }
    if (a + 1u < level.n) {
        scan_out[a + 1u] = tile[2u * lid + 1u];
    }
}

// Adds the scanned total of all earlier blocks (sums, after its own scan) to a block.
@compute @workgroup_size(SCAN_THREADS)
fn scan_add(@builtin(workgroup_id) wid: vec3<u32>,
            @builtin(local_invocation_index) lid: u32) {
    let add = sums[wid.x];
    let a = wid.x * SCAN_BLOCK + 2u * lid;
    if (a < level.n) {
        scan_out[a] += add;
    }
    if (a + 1u < level.n) {
        scan_out[a + 1u] += add;
    }
}
