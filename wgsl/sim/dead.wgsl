// The end of every step: the slots released during it (release.wgsl, a bit a slot) go back to
// DeadList in slot order, in one workgroup. A mark a slot, its prefix sum over the pool and a
// push pass cost 0.8 ms a step at 50k on llvmpipe, when nothing had died, against a word for
// 32 slots that one workgroup reads (1/32 of the loads; no scan levels, no indirect
// dispatches): each invocation counts the marks of a run of words, the workgroup scans the
// counts, each pushes its run's slots from its offset and clears the words it read, so the
// marks are all zero again for the next step.
#include "sim/common.wgsl"

// common.wgsl's helpers name the uniforms; this pass uses none of them (not in its layout).
@group(0) @binding(0) var<uniform> u: SimUniforms;
@group(0) @binding(3) var<storage, read_write> dead_list: array<u32>;
@group(0) @binding(7) var<storage, read_write> counters: Counters;
@group(0) @binding(15) var<storage, read_write> released: array<u32>;

const RETURN_THREADS: u32 = 256u;

// Per invocation: the marks in its run of words, then the inclusive prefix sum of those.
var<workgroup> marks: array<u32, RETURN_THREADS>;
// DeadList's count before the push.
var<workgroup> free_before: u32;

@compute @workgroup_size(RETURN_THREADS)
fn dead_return(@builtin(local_invocation_index) t: u32) {
    // Only slots handed out were ever marked (Counters.high_water; emit.wgsl).
    let words = (atomicLoad(&counters.high_water) + 31u) / 32u;
    let run = (words + RETURN_THREADS - 1u) / RETURN_THREADS;
    let lo = min(t * run, words);
    let hi = min(lo + run, words);
    var count = 0u;
    for (var w = lo; w < hi; w++) {
        count += countOneBits(released[w]);
    }
    marks[t] = count;
    if (t == 0u) {
        free_before = atomicLoad(&counters.dead);
    }
    workgroupBarrier();
    // Hillis-Steele: after the step of distance d, marks[t] sums the 2 d runs up to t.
    for (var d = 1u; d < RETURN_THREADS; d <<= 1u) {
        let below = select(0u, marks[max(t, d) - d], t >= d);
        workgroupBarrier();
        marks[t] += below;
        workgroupBarrier();
    }
    var at = free_before + marks[t] - count;
    for (var w = lo; w < hi; w++) {
        var bits = released[w];
        if (bits != 0u) {
            released[w] = 0u;
        }
        for (; bits != 0u; bits &= bits - 1u) {
            dead_list[at] = 32u * w + firstTrailingBit(bits);
            at++;
        }
    }
    if (t == RETURN_THREADS - 1u) {
        let n = marks[t];
        atomicAdd(&counters.dead, n);
        atomicAdd(&counters.killed, n);
    }
}
