// Sun shafts as a post-process (GPU Gems 3, ch. 13). fs_occlusion draws, at reduced size, the
// sun white, the open sky dark blue and everything else black (opaque objects by the eye's
// scene depth, the smoke by its coverage in the eye buffer); fs_blur smears that image
// radially toward the sun's screen position. The result is added in the composite.
#include "render/frame.wgsl"
#include "render/trace.wgsl"
#include "render/fullscreen.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var scene_depth: texture_depth_2d;
@group(0) @binding(2) var eye_buffer: texture_2d<f32>;
@group(0) @binding(3) var linear_sampler: sampler;
@group(0) @binding(4) var occlusion: texture_2d<f32>;

const BACKGROUND: vec3<f32> = vec3<f32>(0.01, 0.015, 0.05);

// Blur samples (RenderParams.shaft_samples), a pipeline constant for the reason SCENE_SPHERES
// is one (trace.wgsl).
override SHAFT_SAMPLES: u32 = 64u;

fn ndc_to_uv(ndc: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
}

@fragment
fn fs_occlusion(v: Fullscreen) -> @location(0) vec4<f32> {
    let uv = ndc_to_uv(v.ndc);
    let size = vec2<f32>(textureDimensions(scene_depth));
    let texel = vec2<i32>(clamp(uv * size, vec2<f32>(0.0), size - 1.0));
    // Depth 1 is the cleared far plane: no opaque object in this pixel.
    let open_sky = textureLoad(scene_depth, texel, 0) >= 1.0;
    if (!open_sky) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let ray = ndc_ray(frame.inv_view_proj, v.ndc);
    let cos_sun = dot(ray[1], frame.light_dir);
    // The disc plus a tight halo (about 5 degrees): a light source a few pixels wide only
    // gives rays where an occluder cuts it exactly.
    let sun = min(step(frame.cos_sun_radius, cos_sun) + 0.6 * pow(max(cos_sun, 0.0), 300.0), 1.0);
    let smoke = textureSampleLevel(eye_buffer, linear_sampler, uv, 0.0).a;
    let c = mix(BACKGROUND, vec3<f32>(1.0), sun) * (1.0 - clamp(smoke, 0.0, 1.0));
    return vec4<f32>(c, 1.0);
}

@fragment
fn fs_blur(v: Fullscreen) -> @location(0) vec4<f32> {
    var uv = ndc_to_uv(v.ndc);
    let samples = max(SHAFT_SAMPLES, 1u);
    let density = frame.shaft_density;
    let weight = frame.shaft_weight;
    let decay = frame.shaft_decay;
    let delta = (uv - frame.sun_uv) * (density / f32(samples));
    var color = textureSampleLevel(occlusion, linear_sampler, uv, 0.0).rgb;
    var fall = 1.0;
    for (var i = 0u; i < samples; i = i + 1u) {
        uv = uv - delta;
        let texel = textureSampleLevel(occlusion, linear_sampler, uv, 0.0).rgb;
        color = color + texel * (fall * weight);
        fall = fall * decay;
    }
    return vec4<f32>(color * (frame.shaft_exposure * frame.shaft_visibility), 1.0);
}
