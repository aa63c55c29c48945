// Sunlight scattered toward the eye by the air around the smoke (RenderParams.shafts =
// "march"), at the eye buffer's size. Each pixel's ray is marched up to the opaque scene
// through a haze that thins away from the box's centre (a Gaussian of 0.3 box diagonals, as
// the smoke's own thinnest part lingers around it, so the haze has no edge and veils the
// backdrop little); at each step the sunlight left by the
// opaque scene (shadow map) and by the smoke (light buffer) is summed, dimmed by the smoke
// between the step and the eye (the smoke volume's extinction). So the shadows of the smoke
// and the spheres show as darker shafts in the air from any view, with the sun on screen or
// not. A static per-pixel jitter of the first step turns banding into fine noise.
#include "render/frame.wgsl"
#include "render/trace.wgsl"
#include "render/fullscreen.wgsl"
#include "render/lighting.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var scene_depth: texture_depth_2d;
@group(0) @binding(2) var shadow_map: texture_depth_2d;
@group(0) @binding(3) var shadow_sampler: sampler_comparison;
@group(0) @binding(4) var light_buffer: texture_2d<f32>;
@group(0) @binding(5) var linear_sampler: sampler;
@group(0) @binding(6) var volume: texture_3d<f32>;

// Steps along each ray (RenderParams.shaft_samples): a pipeline constant, as in shafts.wgsl.
override MARCH_STEPS: u32 = 48u;

// Jimenez's interleaved gradient noise: a per-pixel offset in 0..1 whose neighbours differ
// (fixed in screen space, so a still camera sees no flicker).
fn jitter(px: vec2<f32>) -> f32 {
    return fract(52.9829189 * fract(dot(px, vec2<f32>(0.06711056, 0.00583715))));
}

@fragment
fn fs_inscatter(v: Fullscreen) -> @location(0) vec4<f32> {
    let ray = ndc_ray(frame.inv_view_proj, v.ndc);  // from the near plane, unit direction
    let depth = textureLoad(scene_depth, vec2<i32>(v.position.xy), 0);
    let cos_forward = max(dot(ray[1], frame.camera_forward), 1e-3);
    let t_scene = (linear_depth(frame, depth) - frame.near) / cos_forward;
    // The haze: density haze.x at the box's centre, exp(-(d / radius)^2) around it; marched
    // where it is above 2 % (d < 2 radius).
    let centre = 0.5 * (frame.box_min + frame.box_max);
    let radius = 0.3 * length(frame.box_max - frame.box_min);
    let oc = ray[0] - centre;
    let b = dot(oc, ray[1]);
    let c = dot(oc, oc) - 4.0 * radius * radius;
    let disc = b * b - c;
    if (disc <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let t0 = max(-b - sqrt(disc), 0.0);
    let t1 = min(-b + sqrt(disc), t_scene);
    if (t1 <= t0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let dt = (t1 - t0) / f32(MARCH_STEPS);
    var t = t0 + dt * jitter(v.position.xy);
    var eye_transmittance = 1.0;
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < MARCH_STEPS; i = i + 1u) {
        let p = ray[0] + ray[1] * t;
        let d = length(p - centre) / radius;
        let haze = exp(-d * d);
        let vis = shadow_visibility(frame, shadow_map, shadow_sampler, p, 1);
        let sun = smoke_transmittance(frame, light_buffer, linear_sampler, p);
        sum = sum + sun * (vis * haze * eye_transmittance * dt);
        let uvw = volume_uvw(frame, p);
        if (inside_volume(uvw)) {
            let sigma = textureSampleLevel(volume, linear_sampler, uvw, 0.0).g;
            eye_transmittance = eye_transmittance * exp(-sigma * dt);
        }
        t = t + dt;
    }
    let phase = hg_phase(frame.haze_g, dot(frame.light_dir, ray[1]));
    return vec4<f32>(sum * (frame.haze * phase * frame.sun_intensity), 1.0);
}
