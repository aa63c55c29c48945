// The opaque scene seen by the eye: a depth pass (before the slices, so the smoke is
// depth-tested against it) and a colour pass (after them, when the light buffer is complete),
// both casting the same rays. Colour is linear HDR; its alpha is the view depth (m) that the
// composite's depth-aware upsampling compares with the eye buffer's scene depth.
#include "render/frame.wgsl"
#include "render/trace.wgsl"
#include "render/fullscreen.wgsl"
#include "render/lighting.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
// What this shader branches on: the frame block's storage view (render/frame.wgsl).
@group(0) @binding(15) var<storage, read> switches: Frame;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;
@group(0) @binding(3) var light_buffer: texture_2d<f32>;
@group(0) @binding(4) var linear_sampler: sampler;
@group(0) @binding(5) var volume: texture_3d<f32>;

@fragment
fn fs_depth(v: Fullscreen) -> @builtin(frag_depth) f32 {
    let ray = ndc_ray(frame.inv_view_proj, v.ndc);
    let hit = trace_scene(frame, ray[0], ray[1], true);
    if (hit.t >= NO_HIT) {
        return 1.0;
    }
    return eye_depth(frame, ray[0] + hit.t * ray[1]);
}

// Sky radiance along a unit world direction: a zenith-horizon gradient, the sun's disc and a
// glow around it (both tinted by the light colour).
fn sky_color(d: vec3<f32>) -> vec3<f32> {
    let up = clamp(d.y, 0.0, 1.0);
    var c = mix(frame.sky_horizon, frame.sky_zenith, sqrt(up));
    c = c * select(1.0, 0.8, d.y < 0.0);
    let cos_sun = dot(d, frame.light_dir);
    let sun = frame.light_color;
    let edge = 1.0 - frame.cos_sun_radius; // 1 - cos(angular radius)
    let rim = 0.15 * edge;
    let disc = smoothstep(frame.cos_sun_radius - rim, frame.cos_sun_radius + rim, cos_sun);
    c = c + sun * (disc * frame.sun_disc_radiance + pow(max(cos_sun, 0.0), 256.0) * 2.0
                   + pow(max(cos_sun, 0.0), 16.0) * 0.25);
    return c;
}

// Sky and ground light on a surface whose normal has vertical component ny: mostly the
// horizon's colour, so shadows read grey-blue rather than saturated blue.
fn ambient_light(ny: f32) -> vec3<f32> {
    let sky = mix(frame.sky_horizon, frame.sky_zenith, 0.3 + 0.3 * ny);
    return sky * frame.ambient * (0.7 + 0.3 * ny);
}

fn albedo(hit: Hit, p: vec3<f32>) -> vec3<f32> {
    if (hit.material == MAT_SPHERE) {
        return frame.sphere_color;
    }
    if (hit.material == MAT_WALL) {
        return frame.wall_color;
    }
    // Ground: optionally 10 cm tiles on the box's floor (they make shadows easy to measure),
    // plain outside.
    let lo = frame.box_min.xz;
    let hi = frame.box_max.xz;
    if (!has_flag(switches, FLAG_GROUND_TILES)) {
        return frame.ground_color;
    }
    if (all(p.xz >= lo) && all(p.xz <= hi)) {
        let tile = floor(p.xz / 0.1);
        let odd = fract(0.5 * (tile.x + tile.y)) > 0.25;
        return frame.ground_color * select(1.0, 0.8, odd);
    }
    return frame.ground_color * 0.85;
}

// The view depth (m) of an eye ray's (origin ray[0], unit direction ray[1]) nearest hit
// `hit`: the far plane's for the sky.
fn view_depth(ray: array<vec3<f32>, 2>, hit: Hit) -> f32 {
    if (hit.t >= NO_HIT) {
        return frame.far;
    }
    return dot(ray[0] + hit.t * ray[1] - frame.camera_pos, frame.camera_forward);
}

// The colour of the scene along one eye ray whose nearest hit is `hit`, and its view depth.
fn shade(ray: array<vec3<f32>, 2>, hit: Hit) -> vec4<f32> {
    if (hit.t >= NO_HIT) {
        return vec4<f32>(sky_color(ray[1]), frame.far);
    }
    let p = ray[0] + hit.t * ray[1];
    let n = hit.normal;
    let sun_dir = frame.light_dir;
    let lambert = max(dot(n, sun_dir), 0.0);
    var direct = vec3<f32>(0.0);
    if (lambert > 0.0) {
        // Offset along the normal against shadow acne on grazing surfaces.
        let q = p + n * 0.004;
        let vis = shadow_visibility(frame, shadow_map, shadow_sampler, q, 3);
        let sunlight = smoke_transmittance(frame, light_buffer, linear_sampler, q);
        direct = sunlight * (frame.sun_intensity * lambert * vis);
    }
    // The sky light is dimmed by the smoke above and around the point (the smoke volume).
    let ambient = ambient_light(n.y) * sky_visibility(frame, switches, volume, linear_sampler, p + n * 0.02);
    // The fire's light (fire_light.wgsl), on what faces it.
    direct = direct + fire_irradiance(frame, switches, p + n * 0.004, n);
    var c = albedo(hit, p) * (direct + ambient);
    // Aerial perspective: far ground fades into the horizon, and all the way into the sky seen
    // in its direction before the ground ends (GROUND_EXTENT), so no second horizon shows
    // where the plane stops.
    var fog = 1.0 - exp(-max(hit.t - frame.fog_start, 0.0) * 0.06);
    var haze = frame.sky_horizon;
    if (hit.material == MAT_GROUND && has_flag(switches, FLAG_GROUND_FADE)) {
        let from_center = length(p.xz - 0.5 * (frame.box_min.xz + frame.box_max.xz));
        let beyond = smoothstep(0.5 * GROUND_EXTENT, GROUND_EXTENT, from_center);
        if (beyond > 0.0) {
            haze = mix(haze, sky_color(ray[1]), beyond);
            fog = max(fog, beyond);
        }
    }
    c = mix(c, haze, fog);
    return vec4<f32>(c, view_depth(ray, hit));
}

// Sub-pixel offsets of the anti-aliased edge: a rotated grid of four (px).
const EDGE_SAMPLES = array<vec2<f32>, 4>(vec2<f32>(-0.125, -0.375), vec2<f32>(0.375, -0.125),
                                         vec2<f32>(0.125, 0.375), vec2<f32>(-0.375, 0.125));

@fragment
fn fs_color(v: Fullscreen) -> @location(0) vec4<f32> {
    let ray = ndc_ray(frame.inv_view_proj, v.ndc);
    let hit = trace_scene(frame, ray[0], ray[1], true);
    // The pixel's extent in NDC, here in uniform control flow (before any branch).
    let ndc_x = dpdx(v.ndc);
    let ndc_y = dpdy(v.ndc);
    if (!has_flag(switches, FLAG_SCENE_ANTIALIAS)) {
        return shade(ray, hit);
    }
    // Four rays inside the pixel, traced (cheap: a plane, the walls, the spheres); where one
    // meets another surface or a jump in distance (a sphere's or a wall's silhouette, the
    // horizon), the colour is their mean: the edge's coverage instead of a stair-step.
    // Elsewhere the centre's shading stands. The depth stays the centre's (the smoke's depth
    // test and soft particles read it).
    let depth = min(hit.t, frame.far);
    var rays: array<array<vec3<f32>, 2>, 4>;
    var hits: array<Hit, 4>;
    var edge = false;
    for (var k = 0u; k < 4u; k++) {
        let o = EDGE_SAMPLES[k];
        rays[k] = ndc_ray(frame.inv_view_proj, v.ndc + o.x * ndc_x + o.y * ndc_y);
        hits[k] = trace_scene(frame, rays[k][0], rays[k][1], true);
        edge = edge || hits[k].material != hit.material
            || abs(min(hits[k].t, frame.far) - depth) > 0.05 * depth;
    }
    if (!edge) {
        return shade(ray, hit);
    }
    var sum = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        sum += shade(rays[k], hits[k]).rgb;
    }
    return vec4<f32>(0.25 * sum, view_depth(ray, hit));
}
