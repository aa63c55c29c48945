// Sunlight and sky light reaching a world point: the opaque shadow map (comparison sampler,
// filtered), the smoke's light buffer (1 - transmitted light per channel, alpha = nearest smoke
// depth from the sun) and the smoke volume (sky visibility, extinction). Needs frame.wgsl. The
// *Level variants are used everywhere: they are legal in vertex shaders and in non-uniform
// control flow.

// Fraction of the sun visible from `world` (0 shadowed .. 1 lit) by the opaque shadow map.
// taps = 1: one bilinear comparison (2x2 PCF by the sampler); taps = 3: 3x3 of those.
fn shadow_visibility(frame: Frame, shadow_map: texture_depth_2d, shadow_sampler: sampler_comparison,
                     world: vec3<f32>, taps: i32) -> f32 {
    let uvz = light_uvz(frame, world);
    // Outside the map (or beyond its depth range) nothing opaque lies between point and sun.
    if (!inside_unit_square(uvz.xy) || uvz.z >= 1.0) {
        return 1.0;
    }
    let ref_depth = uvz.z - SHADOW_BIAS;
    if (taps <= 1) {
        return textureSampleCompareLevel(shadow_map, shadow_sampler, uvz.xy, ref_depth);
    }
    let texel = 1.0 / vec2<f32>(textureDimensions(shadow_map));
    var sum = 0.0;
    for (var y = -1; y <= 1; y = y + 1) {
        for (var x = -1; x <= 1; x = x + 1) {
            let uv = uvz.xy + vec2<f32>(f32(x), f32(y)) * texel;
            sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv, ref_depth);
        }
    }
    return sum / 9.0;
}

// The light buffer with clamp-to-border emulated: outside it, no smoke has been drawn, so the
// border value is the cleared one: (1 - light colour, depth 1 = farthest).
fn light_buffer_at(frame: Frame, light_buffer: texture_2d<f32>, linear: sampler,
                   uv: vec2<f32>) -> vec4<f32> {
    let value = textureSampleLevel(light_buffer, linear, uv, 0.0);
    let border = vec4<f32>(1.0 - frame.light_color, 1.0);
    return select(border, value, inside_unit_square(uv));
}

// Sunlight (rgb, 0..light colour) left after the smoke, for an opaque surface point. The light
// buffer holds the smoke's whole shadow; its alpha (the smoke nearest the sun) limits the
// shadow to points farther from the sun than the smoke, with a ramp of one sprite radius.
fn smoke_transmittance(frame: Frame, light_buffer: texture_2d<f32>, linear: sampler,
                       world: vec3<f32>) -> vec3<f32> {
    let uvz = light_uvz(frame, world);
    let lb = light_buffer_at(frame, light_buffer, linear, uvz.xy);
    let ramp = frame.smoke_depth_ramp;
    let behind = smoothstep(lb.a - ramp, lb.a + ramp, uvz.z);
    return mix(frame.light_color, max(1.0 - lb.rgb, vec3<f32>(0.0)), behind);
}

// Henyey-Greenstein phase function relative to isotropic scattering (4 pi p(theta)), so g = 0
// gives exactly 1. cos_theta: cosine between the light's travel and the scattered direction.
fn hg_phase(g: f32, cos_theta: f32) -> f32 {
    let g2 = g * g;
    let denom = max(1.0 + g2 - 2.0 * g * cos_theta, 1e-4);
    return (1.0 - g2) / (denom * sqrt(denom));
}

// The smoke's two-lobe phase (Frame.phase_g, phase_back_g, phase_back), both
// asymmetries times `scale` (the multiple-scattering octaves flatten it).
fn smoke_phase(frame: Frame, cos_theta: f32, scale: f32) -> f32 {
    return mix(hg_phase(frame.phase_g * scale, cos_theta),
               hg_phase(frame.phase_back_g * scale, cos_theta), frame.phase_back);
}

fn inside_volume(uvw: vec3<f32>) -> bool {
    return all(uvw >= vec3<f32>(0.0)) && all(uvw <= vec3<f32>(1.0));
}

// Fraction of the sky light that reaches `world` through the smoke (the smoke volume's r),
// 1 outside the volume or with ambient occlusion off. It eases to 1 over the volume's outer
// four cells, so the ground does not show the volume's edge as a step.
fn sky_visibility(frame: Frame, switches: Frame, volume: texture_3d<f32>, linear: sampler,
                  world: vec3<f32>) -> f32 {
    if (!has_flag(switches, FLAG_AMBIENT_OCCLUSION)) {
        return 1.0;
    }
    let uvw = volume_uvw(frame, world);
    if (!inside_volume(uvw)) {
        return 1.0;
    }
    let cells = uvw * frame.volume_dims;
    let edge = min(cells, frame.volume_dims - cells);
    let inward = smoothstep(0.0, 4.0, min(edge.x, min(edge.y, edge.z)));
    return mix(1.0, textureSampleLevel(volume, linear, uvw, 0.0).r, inward);
}

// The fire's light reaching `world` (rgb irradiance, HDR, on the scale of sun_intensity): each
// of the frame's fire lights (fire_light.wgsl) gives its intensity over the squared distance
// plus its spread squared (a glow the size of its spread, not a point), times the cosine to a
// surface of unit normal `normal`; a point in the smoke (normal 0) takes it from every side
// alike, and only outside the glow: within its spread the smoke is the glow itself (most of
// it optically thick), whose light the point model would count again. No shadows: the glow
// lights what faces it.
fn fire_irradiance(frame: Frame, switches: Frame, world: vec3<f32>,
                   normal: vec3<f32>) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    for (var k = 0u; k < switches.fire_count; k = k + 1u) {
        let light = frame.fire_lights[k];
        let to = light.position - world;
        let d2 = dot(to, to);
        var cosine = 1.0;
        if (dot(normal, normal) > 0.0) {
            cosine = max(dot(normal, to) * inverseSqrt(max(d2, 1e-8)), 0.0);
        } else {
            cosine = smoothstep(0.5 * light.spread, 1.5 * light.spread, sqrt(d2));
        }
        sum = sum + light.intensity * (cosine / (d2 + light.spread * light.spread + 1e-4));
    }
    return sum;
}
