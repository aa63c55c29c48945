// The last two passes. fs_composite (HDR, RGBA16F): the premultiplied eye buffer over the
// opaque scene, plus the sun shafts tinted by the sun's colour. fs_tonemap: exposure, the ACES
// filmic curve (Narkowicz's fit), and the sRGB encoding when the target format does not do it.
#include "render/frame.wgsl"
#include "render/trace.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var scene_color: texture_2d<f32>;
@group(0) @binding(2) var eye_buffer: texture_2d<f32>;
@group(0) @binding(3) var shafts: texture_2d<f32>;
@group(0) @binding(4) var linear_sampler: sampler;
@group(0) @binding(5) var hdr_image: texture_2d<f32>;

// 1.0 when the target is an -srgb format (the hardware encodes), 0.0 for a linear unorm one.
override TARGET_IS_SRGB: f32 = 1.0;
// Tone-mapping exposure (RenderParams.exposure): a pipeline constant, no uniform traffic.
override EXPOSURE: f32 = 1.0;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> Fullscreen {
    return fullscreen_vertex(i);
}

@fragment
fn fs_composite(v: Fullscreen) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(v.position.xy);
    let scene = textureLoad(scene_color, texel, 0).rgb;
    let uv = vec2<f32>(v.ndc.x * 0.5 + 0.5, 0.5 - v.ndc.y * 0.5);
    // The eye buffer may be smaller than the output (RenderParams.eye_scale): filter it up.
    let smoke = textureSampleLevel(eye_buffer, linear_sampler, uv, 0.0);
    let rays = textureSampleLevel(shafts, linear_sampler, uv, 0.0).rgb;
    let sun = frame.light_color.rgb * frame.light_color.w;
    let c = scene * (1.0 - clamp(smoke.a, 0.0, 1.0)) + smoke.rgb + rays * sun;
    return vec4<f32>(c, 1.0);
}

fn aces(x: vec3<f32>) -> vec3<f32> {
    let a = 2.51;
    let b = 0.03;
    let c = 2.43;
    let d = 0.59;
    let e = 0.14;
    return clamp((x * (a * x + b)) / (x * (c * x + d) + e), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_tonemap(v: Fullscreen) -> @location(0) vec4<f32> {
    let hdr = textureLoad(hdr_image, vec2<i32>(v.position.xy), 0).rgb;
    let mapped = aces(max(hdr, vec3<f32>(0.0)) * EXPOSURE);
    let out = select(srgb_encode(mapped), mapped, TARGET_IS_SRGB > 0.5);
    return vec4<f32>(out, 1.0);
}

// Diagnostic views (Renderer.view): one of the graph's textures stretched over the target,
// instead of the final image. Depth: the shadow map, near the sun dark. Colour: the light
// buffer as transmitted light (1 - rgb, VIEW_INVERT = 1) or the shaft occlusion image.
@group(0) @binding(6) var view_depth: texture_depth_2d;
@group(0) @binding(7) var view_color: texture_2d<f32>;

override VIEW_INVERT: f32 = 0.0;

fn view_texel(ndc: vec2<f32>, size: vec2<u32>) -> vec2<i32> {
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let s = vec2<f32>(size);
    return vec2<i32>(clamp(uv * s, vec2<f32>(0.0), s - 1.0));
}

fn view_output(c: vec3<f32>) -> vec4<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return vec4<f32>(select(srgb_encode(x), x, TARGET_IS_SRGB > 0.5), 1.0);
}

@fragment
fn fs_view_depth(v: Fullscreen) -> @location(0) vec4<f32> {
    let d = textureLoad(view_depth, view_texel(v.ndc, textureDimensions(view_depth)), 0);
    return view_output(vec3<f32>(d));
}

@fragment
fn fs_view_color(v: Fullscreen) -> @location(0) vec4<f32> {
    let c = textureLoad(view_color, view_texel(v.ndc, textureDimensions(view_color)), 0).rgb;
    return view_output(mix(c, 1.0 - c, VIEW_INVERT));
}
