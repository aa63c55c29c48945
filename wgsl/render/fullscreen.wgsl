// The full-screen triangle of the passes that shade every pixel of a target (shadow map,
// opaque scene, in-scattering, sun shafts, light blur, composite and tone map): vertex i of 3
// covers the viewport, and `ndc` is interpolated (x right, y up, -1..1), so a fragment knows
// its NDC without knowing the target's size.
struct Fullscreen {
    @builtin(position) position: vec4<f32>,
    @location(0) ndc: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> Fullscreen {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    let ndc = uv * 2.0 - 1.0;
    return Fullscreen(vec4<f32>(ndc, 0.0, 1.0), ndc);
}
