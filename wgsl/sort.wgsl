// Bitonic sort of u32 key/value pairs, ascending by key, in place (the report's sort; Peters,
// Schulz-Hildebrandt & Luttenberger 2010). The dispatch plan is made on the CPU by
// pywgsmoke/gpu/sort.py, which also holds the twin of step_workgroups() below.
//
// The network is the "flip then disperse" form: the first step of a stage with blocks of 2^b
// compares i with its mirror in the block, the following steps compare i with i + d for
// d = 2^(b-2) .. 1. Every compare puts the minimum at the lower index, so every run ends
// ascending and a virtual +inf past the count never moves: it is never stored, and
// loading it as PAD_KEY with a strict `>` compare means it can never move into the sorted
// part (a real key 0xFFFFFFFF ties with it and stays put). Any count works without padding
// in memory.

// BLOCK, BLOCK_LOG2, THREADS and the kinds of step, as the plan has them
// (pywgsmoke/gpu/sort.py).
#include "gen/sort.wgsl"

// Invocations per workgroup of the local kernels: a round keeps BLOCK / GROUP = 64 of them
// busy. 256 (192 idle ones waiting at every barrier) measured 2.2x slower on llvmpipe; any
// value >= 64 gives the same result.
override LOCAL_THREADS: u32 = 64u;
const PAD_KEY: u32 = 0xFFFFFFFFu;

// One dispatch of the plan, one 256-byte uniform slot each (dynamic offset).
struct Step {
    kind: u32,
    stage_log2: u32,  // the stage's blocks are 2^stage_log2 long (local: the last stage done)
    dist_log2: u32,   // compare distance of the first step; a flip's is half its block
    steps: u32,       // compare steps this dispatch does
}

// The element count the kernels sort; the tail past it is left as it is.
struct SortState {
    count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<storage, read_write> keys: array<u32>;
@group(0) @binding(1) var<storage, read_write> values: array<u32>;
@group(0) @binding(2) var<storage, read> state: SortState;
@group(0) @binding(3) var<uniform> step: Step;

var<workgroup> wkeys: array<u32, BLOCK>;
var<workgroup> wvalues: array<u32, BLOCK>;

// ---------------------------------------------------------------------------------------
// Register groups. Every kernel works in rounds: an invocation holds a group of 8 elements in
// registers, does up to 3 consecutive compare steps of one stage among them and writes them
// back, so a round costs one trip through memory (and one barrier) instead of three. The
// group indices below are literals or fixed loop counters, so the compiler keeps k and v in
// registers. Measured on llvmpipe: indices computed at run time put the group in memory (3x
// slower); groups of 32 spill (5x slower); groups of 16 in the workgroup rounds cost as much
// per element-step as 8 (they pay off in sort_particle, by saving dispatches).

const GROUP: u32 = 8u;

struct Group {
    k: array<u32, GROUP>,
    v: array<u32, GROUP>,
}

// Position of element m of group g of 2^size_log2 elements (8 or 16, a literal at every call)
// for a round whose first distance is 2^dist_log2 (>= half the group): base + low + m * d0
// with d0 = 2^(dist_log2 + 1 - size_log2). In a flip round the upper half uses the mirrored
// low offset, which keeps the group closed under the mirror compares.
fn group_pos(g: u32, m: u32, dist_log2: u32, flip: bool, size_log2: u32) -> u32 {
    let d0_log2 = dist_log2 + 1u - size_log2;
    let low = g & ((1u << d0_log2) - 1u);
    let base = (g >> d0_log2) << (dist_log2 + 1u);
    let off = select(low, (1u << d0_log2) - 1u - low, flip && m >= (1u << (size_log2 - 1u)));
    return base + off + (m << d0_log2);
}

// Keys (a, b) with values (va, vb) in ascending key order: (key, key, value, value). Branch
// free: invocations run as SIMD lanes on CPU drivers.
fn ordered(a: u32, b: u32, va: u32, vb: u32) -> vec4<u32> {
    return select(vec4<u32>(a, b, va, vb), vec4<u32>(b, a, vb, va), a > b);
}

fn cmp(grp: ptr<function, Group>, lo: u32, hi: u32) {
    let r = ordered((*grp).k[lo], (*grp).k[hi], (*grp).v[lo], (*grp).v[hi]);
    (*grp).k[lo] = r.x;
    (*grp).k[hi] = r.y;
    (*grp).v[lo] = r.z;
    (*grp).v[hi] = r.w;
}

// The first `steps` (1..3) steps of a round: distances 4, 2, 1 in group elements; a flip
// round's first step compares mirrors.
fn compare_group(grp: ptr<function, Group>, steps: u32, flip: bool) {
    if (flip) {
        cmp(grp, 0u, 7u); cmp(grp, 1u, 6u); cmp(grp, 2u, 5u); cmp(grp, 3u, 4u);
    } else {
        cmp(grp, 0u, 4u); cmp(grp, 1u, 5u); cmp(grp, 2u, 6u); cmp(grp, 3u, 7u);
    }
    if (steps > 1u) {
        cmp(grp, 0u, 2u); cmp(grp, 1u, 3u); cmp(grp, 4u, 6u); cmp(grp, 5u, 7u);
    }
    if (steps > 2u) {
        cmp(grp, 0u, 1u); cmp(grp, 2u, 3u); cmp(grp, 4u, 5u); cmp(grp, 6u, 7u);
    }
}

// Stages 1-3 on 8 contiguous elements: sorted ascending.
fn sort_group(grp: ptr<function, Group>) {
    cmp(grp, 0u, 1u); cmp(grp, 2u, 3u); cmp(grp, 4u, 5u); cmp(grp, 6u, 7u);
    cmp(grp, 0u, 3u); cmp(grp, 1u, 2u); cmp(grp, 4u, 7u); cmp(grp, 5u, 6u);
    cmp(grp, 0u, 1u); cmp(grp, 2u, 3u); cmp(grp, 4u, 5u); cmp(grp, 6u, 7u);
    compare_group(grp, 3u, true);
}

// Global memory, at positions base + pos; past n: virtual +inf, never stored.
fn load_global(grp: ptr<function, Group>, base: u32, g: u32, dist_log2: u32, flip: bool, n: u32) {
    for (var m = 0u; m < GROUP; m++) {
        let i = base + group_pos(g, m, dist_log2, flip, 3u);
        if (i < n) {
            (*grp).k[m] = keys[i];
            (*grp).v[m] = values[i];
        } else {
            (*grp).k[m] = PAD_KEY;
        }
    }
}

fn store_global(grp: ptr<function, Group>, base: u32, g: u32, dist_log2: u32, flip: bool, n: u32) {
    for (var m = 0u; m < GROUP; m++) {
        let i = base + group_pos(g, m, dist_log2, flip, 3u);
        if (i < n) {
            keys[i] = (*grp).k[m];
            values[i] = (*grp).v[m];
        }
    }
}

// Workgroup memory holds the whole block, padding included, so no bounds here.
fn load_shared(grp: ptr<function, Group>, g: u32, dist_log2: u32, flip: bool) {
    for (var m = 0u; m < GROUP; m++) {
        let i = group_pos(g, m, dist_log2, flip, 3u);
        (*grp).k[m] = wkeys[i];
        (*grp).v[m] = wvalues[i];
    }
}

fn store_shared(grp: ptr<function, Group>, g: u32, dist_log2: u32, flip: bool) {
    for (var m = 0u; m < GROUP; m++) {
        let i = group_pos(g, m, dist_log2, flip, 3u);
        wkeys[i] = (*grp).k[m];
        wvalues[i] = (*grp).v[m];
    }
}

// ---------------------------------------------------------------------------------------
// Local kernels: one 512-element block per workgroup. The block lives in workgroup memory
// between rounds; each round keeps 64 invocations busy with 8 elements each.
// The first round reads global memory and the last writes it, straight from registers.

const GROUPS_PER_BLOCK: u32 = BLOCK / GROUP;

// One round in workgroup memory; the last round of the kernel writes global memory instead.
fn round_shared(t: u32, dist_log2: u32, steps: u32, flip: bool) {
    if (t < GROUPS_PER_BLOCK) {
        var grp: Group;
        load_shared(&grp, t, dist_log2, flip);
        compare_group(&grp, steps, flip);
        store_shared(&grp, t, dist_log2, flip);
    }
}

// The last round of a stage (distances 4, 2, 1), to global memory when it ends the kernel.
fn round_end(t: u32, base: u32, n: u32, to_global: bool) {
    if (t < GROUPS_PER_BLOCK) {
        var grp: Group;
        load_shared(&grp, t, 2u, false);
        compare_group(&grp, 3u, false);
        if (to_global) {
            store_global(&grp, base, t, 2u, false, n);
        } else {
            store_shared(&grp, t, 2u, false);
        }
    }
}

// Stages 1 .. min(step.stage_log2, 9): sorted runs of 2^stage per block. Written out round
// by round (distances in the comments; F: flip): literal arguments let the compiler fold
// each round, and a loop carrying the registers across barriers measured 3x slower.
@compute @workgroup_size(LOCAL_THREADS)
fn sort_particle_local(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) t: u32,
) {
    let n = state.count;
    let base = wid.x * BLOCK;
    // Uniform per workgroup (state, step and wid are), so every barrier and return below is
    // in uniform control flow.
    if (base >= n) {
        return;
    }
    let last = min(step.stage_log2, BLOCK_LOG2);
    if (t < GROUPS_PER_BLOCK) {
        // 8 contiguous elements (a round of distance 4's group), sorted: stages 1-3.
        var grp: Group;
        load_global(&grp, base, t, 2u, false, n);
        sort_group(&grp);
        if (last <= 3u) {
            store_global(&grp, base, t, 2u, false, n);
        } else {
            store_shared(&grp, t, 2u, false);
        }
    }
    if (last <= 3u) {
        return;
    }
    workgroupBarrier();
    round_shared(t, 3u, 1u, true);          // stage 4: 8F
    workgroupBarrier();
    round_end(t, base, n, last == 4u);      //          4 2 1
    if (last == 4u) {
        return;
    }
    workgroupBarrier();
    round_shared(t, 4u, 2u, true);          // stage 5: 16F 8
    workgroupBarrier();
    round_end(t, base, n, last == 5u);
    if (last == 5u) {
        return;
    }
    workgroupBarrier();
    round_shared(t, 5u, 3u, true);          // stage 6: 32F 16 8
    workgroupBarrier();
    round_end(t, base, n, last == 6u);
    if (last == 6u) {
        return;
    }
    workgroupBarrier();
    round_shared(t, 6u, 1u, true);          // stage 7: 64F
    workgroupBarrier();
    round_shared(t, 5u, 3u, false);         //          32 16 8
    workgroupBarrier();
    round_end(t, base, n, last == 7u);
    if (last == 7u) {
        return;
    }
    workgroupBarrier();
    round_shared(t, 7u, 2u, true);          // stage 8: 128F 64
    workgroupBarrier();
    round_shared(t, 5u, 3u, false);         //          32 16 8
    workgroupBarrier();
    round_end(t, base, n, last == 8u);
    if (last == 8u) {
        return;
    }
    workgroupBarrier();
    round_shared(t, 8u, 3u, true);          // stage 9: 256F 128 64
    workgroupBarrier();
    round_shared(t, 5u, 3u, false);         //          32 16 8
    workgroupBarrier();
    round_end(t, base, n, true);
}

// The disperse steps of distance 256 .. 1 that end every stage longer than a block, in three
// rounds.
@compute @workgroup_size(LOCAL_THREADS)
fn sort_particle_local_inner(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) t: u32,
) {
    let n = state.count;
    let base = wid.x * BLOCK;
    if (base >= n) {
        return;
    }
    let busy = t < GROUPS_PER_BLOCK;
    var grp: Group;
    if (busy) {
        load_global(&grp, base, t, 8u, false, n);
        compare_group(&grp, 3u, false);
        store_shared(&grp, t, 8u, false);
    }
    workgroupBarrier();
    if (busy) {
        load_shared(&grp, t, 5u, false);
        compare_group(&grp, 3u, false);
        store_shared(&grp, t, 5u, false);
    }
    workgroupBarrier();
    if (busy) {
        load_shared(&grp, t, 2u, false);
        compare_group(&grp, 3u, false);
        store_global(&grp, base, t, 2u, false, n);
    }
}

// ---------------------------------------------------------------------------------------
// Global kernel: consecutive steps of one stage with distances >= the block, one register
// group per invocation; the loop over steps is on the CPU. Pipelines with WIDE = true do 4
// steps on groups of 16 (fewer dispatches), the others 1 to 3 (step.steps) on groups of 8.

override WIDE: bool = false;

struct Group16 {
    k: array<u32, 16>,
    v: array<u32, 16>,
}

fn cmp16(grp: ptr<function, Group16>, lo: u32, hi: u32) {
    let r = ordered((*grp).k[lo], (*grp).k[hi], (*grp).v[lo], (*grp).v[hi]);
    (*grp).k[lo] = r.x;
    (*grp).k[hi] = r.y;
    (*grp).v[lo] = r.z;
    (*grp).v[hi] = r.w;
}

fn sort_particle_wide(g: u32, n: u32) {
    let flip = step.dist_log2 + 1u == step.stage_log2;
    if (group_pos(g, 0u, step.dist_log2, flip, 4u) >= n) {
        return;
    }
    var grp: Group16;
    for (var m = 0u; m < 16u; m++) {
        let i = group_pos(g, m, step.dist_log2, flip, 4u);
        if (i < n) {
            grp.k[m] = keys[i];
            grp.v[m] = values[i];
        } else {
            grp.k[m] = PAD_KEY;
        }
    }
    if (flip) {
        for (var m = 0u; m < 8u; m++) {
            cmp16(&grp, m, 15u - m);
        }
    } else {
        for (var m = 0u; m < 8u; m++) {
            cmp16(&grp, m, m + 8u);
        }
    }
    for (var m = 0u; m < 16u; m++) {
        if ((m & 4u) == 0u) {
            cmp16(&grp, m, m + 4u);
        }
    }
    for (var m = 0u; m < 16u; m++) {
        if ((m & 2u) == 0u) {
            cmp16(&grp, m, m + 2u);
        }
    }
    for (var m = 0u; m < 16u; m += 2u) {
        cmp16(&grp, m, m + 1u);
    }
    for (var m = 0u; m < 16u; m++) {
        let i = group_pos(g, m, step.dist_log2, flip, 4u);
        if (i < n) {
            keys[i] = grp.k[m];
            values[i] = grp.v[m];
        }
    }
}

@compute @workgroup_size(THREADS)
fn sort_particle(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = state.count;
    if (WIDE) {
        sort_particle_wide(gid.x, n);
        return;
    }
    let flip = step.dist_log2 + 1u == step.stage_log2;
    if (group_pos(gid.x, 0u, step.dist_log2, flip, 3u) >= n) {
        return;
    }
    var grp: Group;
    load_global(&grp, 0u, gid.x, step.dist_log2, flip, n);
    compare_group(&grp, step.steps, flip);
    store_global(&grp, 0u, gid.x, step.dist_log2, flip, n);
}

// ---------------------------------------------------------------------------------------
// Counts that live on the GPU: one invocation copies the count into the sorter's state and
// writes the indirect dispatch arguments of every step of the capacity's plan, so a small
// count in a big capacity costs only the workgroups it needs.

struct PrepareArgs {
    word: u32,      // index of the count in count_src (u32 words from the binding's offset)
    capacity: u32,  // a counter past the capacity is clamped: the sort never leaves the buffers
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(4) var<storage, read> count_src: array<u32>;
@group(0) @binding(5) var<storage, read_write> prepared: SortState;
@group(0) @binding(6) var<storage, read_write> dispatch_args: array<u32>;
@group(0) @binding(7) var<storage, read> plan_slots: array<vec4<u32>>;  // 16 per Step slot
@group(0) @binding(8) var<uniform> prepare_args: PrepareArgs;

// Workgroups a step needs for n elements; twin of pywgsmoke.gpu.sort.step_workgroups.
fn step_workgroups(s: vec4<u32>, n: u32) -> u32 {
    if (n <= 1u) {
        return 0u;
    }
    let kind = s.x;
    let stage_log2 = s.y;
    if (kind == KIND_LOCAL) {
        return (n + BLOCK - 1u) / BLOCK;
    }
    // A stage whose half block holds all n elements has nothing left to compare.
    if ((1u << (stage_log2 - 1u)) >= n) {
        return 0u;
    }
    if (kind == KIND_LOCAL_INNER) {
        return (n + BLOCK - 1u) / BLOCK;
    }
    let chunk_log2 = s.z + 1u;
    let d0_log2 = chunk_log2 - select(3u, 4u, s.w == 4u);  // groups of 8, or 16 for 4 steps
    let groups = ((n >> chunk_log2) << d0_log2) + min(n & ((1u << chunk_log2) - 1u), 1u << d0_log2);
    return (groups + THREADS - 1u) / THREADS;
}

@compute @workgroup_size(1)
fn sort_prepare() {
    let n = min(count_src[prepare_args.word], prepare_args.capacity);
    prepared.count = n;
    let steps = arrayLength(&plan_slots) / 16u;
    for (var i = 0u; i < steps; i++) {
        dispatch_args[3u * i] = step_workgroups(plan_slots[16u * i], n);
        dispatch_args[3u * i + 1u] = 1u;
        dispatch_args[3u * i + 2u] = 1u;
    }
}
