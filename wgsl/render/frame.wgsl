// The renderer's per-frame block, shared by every render pass: the struct Frame and the
// constants the shaders share with Python are generated from pywgsmoke/render/frame.py (FRAME).
//
// Two views of one buffer: the passes read its values from `var<uniform> frame` (binding 0),
// and what they branch on from `var<storage, read> switches` (binding 15). Mesa 22's lavapipe
// inlines uniform-buffer values a shader branches on and compiles the shader again each time
// the buffer is bound, keeping every copy: the eye slices' pipeline, bound once a slice, grew
// the process and slowed every slice (docs/benchmarks.md, Decisions). Storage it does not
// inline, but loads per lane where it broadcasts a uniform, so the values stay uniform. A helper's `switches: Frame`
// parameter is what it branches on.
//
// Spaces: world (m, +Y up); eye clip (view_proj); light clip (light_view_proj, orthographic
// along -light_dir, NDC depth 0 nearest the sun); texture uv (0..1, +Y down).
#include "gen/frame.wgsl"

// World position -> light clip (ortho: w = 1), then uv (+Y down) and depth 0..1.
fn light_uvz(frame: Frame, world: vec3<f32>) -> vec3<f32> {
    let clip = frame.light_view_proj * vec4<f32>(world, 1.0);
    return vec3<f32>(clip.x * 0.5 + 0.5, 0.5 - clip.y * 0.5, clip.z);
}

fn inside_unit_square(uv: vec2<f32>) -> bool {
    return all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0));
}

fn has_flag(switches: Frame, bit: u32) -> bool {
    return (switches.flags & bit) != 0u;
}

// Eye NDC depth (0 near .. 1 far, perspectiveRH_ZO) -> view depth along camera_forward, m.
fn linear_depth(frame: Frame, ndc_depth: f32) -> f32 {
    let near = frame.near;
    let far = frame.far;
    return near * far / (far - ndc_depth * (far - near));
}

// The smoke volume's texture coordinate (0..1 per axis) of a world point.
fn volume_uvw(frame: Frame, world: vec3<f32>) -> vec3<f32> {
    return (world - frame.volume_min) / (frame.volume_cell * frame.volume_dims);
}
