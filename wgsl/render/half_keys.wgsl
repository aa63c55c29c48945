// The drawing order of the smoke, built on the GPU each frame (SortList of the seed):
// build_keys appends (key, slot) for every living particle, key = the order-preserving u32 of
// dot(position, half_vector), so the ascending bitonic sort gives the slices' order (first the
// particles the sun's light meets first). slice_args then turns the sorted count N into one
// indirect draw per slice: slice s draws sorted entries [s N / S, (s + 1) N / S), so every
// particle is drawn whatever N mod S is (the last slices take the remainder in turns).
#include "sim/particle.wgsl"
#include "sort_keys.wgsl"
#include "render/frame.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
// What this shader branches on: the frame block's storage view (render/frame.wgsl).
@group(0) @binding(15) var<storage, read> switches: Frame;
@group(0) @binding(1) var<storage, read> particles: array<Particle>;
@group(0) @binding(2) var<storage, read_write> keys: array<u32>;
@group(0) @binding(3) var<storage, read_write> values: array<u32>;
@group(0) @binding(4) var<storage, read_write> counter: array<atomic<u32>>;

@compute @workgroup_size(256)
fn build_keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    let slot = gid.x;
    if (slot >= switches.capacity) {
        return;
    }
    let p = particles[slot];
    // `> 0` is false for NaN too: a corrupt slot is not drawn.
    if (!(p.lifetime > 0.0)) {
        return;
    }
    let index = atomicAdd(&counter[0], 1u);
    keys[index] = f32_to_sortable_u32(dot(p.position, frame.half_vector));
    values[index] = slot;
}

// One draw_indirect record: vertex_count, instance_count, first_vertex, first_instance.
// Six vertices (two triangles) per particle; the vertex shader finds its particle as
// vertex_index / 6, so no first_instance (an optional WebGPU feature) is needed.
@group(0) @binding(5) var<storage, read> sorted_count: array<u32>;
@group(0) @binding(6) var<storage, read_write> draw_args: array<vec4<u32>>;

// First sorted index of slice s of `slices` over n entries: floor(s n / slices), computed
// without overflowing u32 for any n (s * (n % slices) < slices^2 <= 2^18).
fn slice_start(s: u32, n: u32, slices: u32) -> u32 {
    return s * (n / slices) + (s * (n % slices)) / slices;
}

@compute @workgroup_size(64)
fn slice_args(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = gid.x;
    let slices = frame.slices;
    if (s >= slices) {
        return;
    }
    let n = min(sorted_count[0], frame.capacity);
    let start = slice_start(s, n, slices);
    let end = slice_start(s + 1u, n, slices);
    draw_args[s] = vec4<u32>(6u * (end - start), 1u, 6u * start, 0u);
}
