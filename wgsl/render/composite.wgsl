// The last two passes. fs_composite (HDR, RGBA16F): the premultiplied eye buffer over the
// opaque scene, plus the light in the air: the ray-marched in-scattering, or the radial sun
// shafts tinted by the sun's colour. The eye buffer and the in-scattering are drawn at the
// eye buffer's size; they are brought up to the output with weights that follow the depth
// (a joint bilateral filter on the full-size scene depth, FLAG_DEPTH_UPSAMPLE), or
// bilinearly. fs_tonemap: exposure, a tone curve (AgX or the report's ACES fit), and the sRGB
// encoding when the target format does not do it.
#include "render/frame.wgsl"
#include "render/fullscreen.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
// What this shader branches on: the frame block's storage view (render/frame.wgsl).
@group(0) @binding(15) var<storage, read> switches: Frame;
@group(0) @binding(1) var scene_color: texture_2d<f32>;  // a = view depth, m
@group(0) @binding(2) var eye_buffer: texture_2d<f32>;
@group(0) @binding(3) var shafts: texture_2d<f32>;
@group(0) @binding(4) var linear_sampler: sampler;
@group(0) @binding(5) var hdr_image: texture_2d<f32>;
@group(0) @binding(8) var scene_depth: texture_depth_2d;  // eye buffer size, NDC depth
@group(0) @binding(9) var inscatter: texture_2d<f32>;
@group(0) @binding(10) var noise: texture_3d<f32>;
@group(0) @binding(11) var noise_sampler: sampler;
@group(0) @binding(12) var eye_place: texture_2d<f32>;  // eye buffer size (slices.wgsl)

#include "render/detail.wgsl"

// 1.0 when the target is an -srgb format (the hardware encodes), 0.0 for a linear unorm one.
override TARGET_IS_SRGB: f32 = 1.0;
// Tone-mapping exposure (RenderParams.exposure): a pipeline constant, no uniform traffic.
override EXPOSURE: f32 = 1.0;
// Tone curve (RenderParams.tone_map): 0 ACES (Narkowicz's fit), 1 AgX.
override TONE_MAP: u32 = 1u;
// Contrast of the display image (RenderParams.tone_contrast): a power of the tone curve's
// 0..1 output, so black and white stay where they are and nothing clips.
override TONE_CONTRAST: f32 = 1.0;

// Relative depth difference at which a low-resolution texel's weight falls to 1/e: a few
// percent separates a silhouette from its background, while a floor seen at a grazing angle
// changes by about 1 % from one eye-buffer texel to the next.
const DEPTH_SIGMA: f32 = 0.04;

// The eye buffer and the in-scattering at output pixel uv, full-size view depth z: the four
// eye-buffer texels of the bilinear footprint, each weighted by how well its scene depth
// matches z. Where none matches (a sliver of a surface thinner than an eye-buffer texel), the
// texel of the 4 x 4 around it nearest in depth alone: the footprint's texels would show the
// smoke behind the sliver over it, in steps that follow the eye buffer's grid.
fn upsampled(uv: vec2<f32>, z: f32) -> array<vec4<f32>, 2> {
    let size = vec2<i32>(textureDimensions(eye_buffer));
    let coord = uv * vec2<f32>(size) - 0.5;
    let base = vec2<i32>(floor(coord));
    let f = coord - floor(coord);
    let tolerance = DEPTH_SIGMA * z + 0.005;
    var smoke = vec4<f32>(0.0);
    var air = vec4<f32>(0.0);
    var total = 0.0;
    for (var k = 0; k < 4; k = k + 1) {
        let o = vec2<i32>(k & 1, k >> 1);
        let texel = clamp(base + o, vec2<i32>(0), size - 1);
        let bilinear = select(1.0 - f.x, f.x, o.x == 1) * select(1.0 - f.y, f.y, o.y == 1);
        let dz = (linear_depth(frame, textureLoad(scene_depth, texel, 0)) - z) / tolerance;
        let w = bilinear * exp(-dz * dz);
        smoke = smoke + w * textureLoad(eye_buffer, texel, 0);
        air = air + w * textureLoad(inscatter, texel, 0);
        total = total + w;
    }
    if (total >= 1e-3) {
        return array<vec4<f32>, 2>(smoke / total, air / total);
    }
    var nearest = clamp(base, vec2<i32>(0), size - 1);
    var nearest_dz = 1e30;
    for (var k = 0; k < 16; k = k + 1) {
        let texel = clamp(base + vec2<i32>(k & 3, k >> 2) - 1, vec2<i32>(0), size - 1);
        let dz = abs(linear_depth(frame, textureLoad(scene_depth, texel, 0)) - z);
        if (dz < nearest_dz) {
            nearest_dz = dz;
            nearest = texel;
        }
    }
    return array<vec4<f32>, 2>(textureLoad(eye_buffer, nearest, 0),
                               textureLoad(inscatter, nearest, 0));
}

// Output texels per m at world point `at`, on a target `height` texels high.
fn texels_per_m(at: vec3<f32>, height: f32) -> f32 {
    let c0 = frame.view_proj * vec4<f32>(at, 1.0);
    let c1 = frame.view_proj * vec4<f32>(at + frame.camera_up, 1.0);
    return length(c1.xy / c1.w - c0.xy / c0.w) * 0.5 * height;
}

// The smoke (premultiplied) at output uv with the detail finer than the eye buffer put back
// (RenderParams.fine_edge). Where the smoke is partly clear it stands at the view depth
// eye_place says (the mean over what the eye sees there); the detail field evaluated there for
// the output's pixels and for the eye buffer's texels gives the part of the density the eye
// buffer could not show, and the smoke's optical depth is scaled by their keeps' ratio, the
// more the clearer it is (a dense core is many layers at many depths, which one point does not
// stand for), its colour with its opacity. The field is read on the plane through that point
// facing the camera (the point's depth along the view left out) and without the flow's
// displacement: the mean depth and a mean velocity over a pixel jump as particles enter and
// leave it, and the finest octaves would flicker with them.
fn fine_edge(uv: vec2<f32>, smoke: vec4<f32>) -> vec4<f32> {
    let a = smoke.a;
    if (a <= 1e-3 || a >= 0.999) {
        return smoke;
    }
    let place = textureSampleLevel(eye_place, linear_sampler, uv, 0.0);
    if (place.w <= 1e-4) {
        return smoke;
    }
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let far = frame.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    let dir = normalize(far.xyz / far.w - frame.camera_pos);
    let depth = place.x / place.w;
    let at = frame.camera_pos + dir * (depth / max(dot(dir, frame.camera_forward), 1e-3));
    let plane = at - frame.camera_forward * depth;
    let still = vec3<f32>(0.0);
    let height = f32(textureDimensions(scene_color).y);
    let per_m = texels_per_m(at, height);
    let fine = detail_noise(plane, still, still, 1.0, per_m);
    let coarse = detail_noise(plane, still, still, 1.0, per_m * frame.eye_height / height);
    let ratio = min(detail_keep(fine) / max(detail_keep(coarse), 0.05), 4.0);
    let tau = -log(1.0 - a) * mix(1.0, ratio, sqrt(1.0 - a));
    return smoke * ((1.0 - exp(-tau)) / a);
}

@fragment
fn fs_composite(v: Fullscreen) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(v.position.xy);
    let scene = textureLoad(scene_color, texel, 0);
    let uv = vec2<f32>(v.ndc.x * 0.5 + 0.5, 0.5 - v.ndc.y * 0.5);
    var smoke: vec4<f32>;
    var air = vec3<f32>(0.0);
    if (has_flag(switches, FLAG_DEPTH_UPSAMPLE)) {
        let both = upsampled(uv, scene.a);
        smoke = both[0];
        air = both[1].rgb;
    } else {
        // The eye buffer may be smaller than the output (RenderParams.eye_scale).
        smoke = textureSampleLevel(eye_buffer, linear_sampler, uv, 0.0);
        air = textureSampleLevel(inscatter, linear_sampler, uv, 0.0).rgb;
    }
    if (has_flag(switches, FLAG_FINE_EDGE)) {
        smoke = fine_edge(uv, smoke);
    }
    var c = scene.rgb * (1.0 - clamp(smoke.a, 0.0, 1.0)) + smoke.rgb;
    if (has_flag(switches, FLAG_SHAFTS_MARCH)) {
        c = c + air;
    }
    if (has_flag(switches, FLAG_SHAFTS_RADIAL)) {
        let rays = textureSampleLevel(shafts, linear_sampler, uv, 0.0).rgb;
        c = c + rays * (frame.light_color * frame.sun_intensity);
    }
    // The smoke's coverage at the output size rides along in alpha: Renderer.matte reads it.
    return vec4<f32>(c, clamp(smoke.a, 0.0, 1.0));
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

// AgX (Sobotka; the form Blender 4 ships): the colour is pulled slightly toward the
// achromatic axis (inset), encoded as log2 over 16.5 stops around middle grey, passed through
// a sigmoid with a long shoulder, and pushed back out (outset). The sigmoid's output is
// display-encoded (a 2.2 power): decoded here, as this shader outputs linear light.
const AGX_INSET = mat3x3<f32>(
    vec3<f32>(0.842479062253094, 0.0423282422610123, 0.0423756549057051),
    vec3<f32>(0.0784335999999992, 0.878468636469772, 0.0784336),
    vec3<f32>(0.0792237451477643, 0.0791661274605434, 0.879142973793104),
);
const AGX_OUTSET = mat3x3<f32>(
    vec3<f32>(1.19687900512017, -0.0528968517574562, -0.0529716355144438),
    vec3<f32>(-0.0980208811401368, 1.15190312990417, -0.0980434501171241),
    vec3<f32>(-0.0990297440797205, -0.0989611768448433, 1.15107367264116),
);
const AGX_MIN_EV: f32 = -12.47393;
const AGX_MAX_EV: f32 = 4.026069;

// The sigmoid as a polynomial fit over the log-encoded 0..1 (Wrensch's approximation).
fn agx_contrast(x: vec3<f32>) -> vec3<f32> {
    let x2 = x * x;
    let x4 = x2 * x2;
    return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2
        + 0.1191 * x - 0.00232;
}

fn agx(c: vec3<f32>) -> vec3<f32> {
    let inset = AGX_INSET * max(c, vec3<f32>(1e-10));
    let encoded = (clamp(log2(inset), vec3<f32>(AGX_MIN_EV), vec3<f32>(AGX_MAX_EV)) - AGX_MIN_EV)
        / (AGX_MAX_EV - AGX_MIN_EV);
    let display = AGX_OUTSET * agx_contrast(encoded);
    return pow(clamp(display, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(2.2));
}

@fragment
fn fs_tonemap(v: Fullscreen) -> @location(0) vec4<f32> {
    let hdr = max(textureLoad(hdr_image, vec2<i32>(v.position.xy), 0).rgb, vec3<f32>(0.0));
    var mapped = aces(hdr * EXPOSURE);
    if (TONE_MAP == 1u) {
        mapped = agx(hdr * EXPOSURE);
    }
    if (TONE_CONTRAST != 1.0) {
        // On the display-encoded values (as AgX's "punchy" look): the mid-tones move, the
        // ends hold.
        mapped = pow(pow(mapped, vec3<f32>(1.0 / 2.2)), vec3<f32>(TONE_CONTRAST * 2.2));
    }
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
