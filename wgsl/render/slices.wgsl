// The smoke's slices (Green 2012, half-angle slicing). Each slice is drawn twice: first into
// the eye buffer, shaded with the light buffer as the slices before it left it; then into the
// light buffer from the sun, darkening what lies beyond. Particles are camera-facing (or
// sun-facing) discs, six vertices each; sorted entry i = vertex_index / 6.
//
// Eye buffer: premultiplied (rgb a, a). Light buffer: rgb = 1 - transmitted light, blended
// (one, one-minus-src); alpha = nearest smoke depth from the sun (light NDC), blended by min.
#include "sim/particle.wgsl"
#include "render/frame.wgsl"
#include "render/lighting.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> particles: array<Particle>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var light_buffer: texture_2d<f32>;
@group(0) @binding(4) var linear_sampler: sampler;
@group(0) @binding(5) var shadow_map: texture_depth_2d;
@group(0) @binding(6) var shadow_sampler: sampler_comparison;

// Corners of the sprite's two triangles, in sprite units (-1..1).
const CORNERS = array<vec2<f32>, 6>(
    vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
    vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
);

struct Sprite {
    @builtin(position) position: vec4<f32>,
    @location(0) corner: vec2<f32>,  // sprite units, r^2 <= 1 inside the disc
    // eye: shaded rgb, a; light: attenuation rgb, depth
    @location(1) @interpolate(flat) color: vec4<f32>,
}

// Opacity factor of a particle by age: 1 until fade_start of its life, then linear to 0.
fn age_fade(p: Particle) -> f32 {
    let age = clamp(1.0 - p.lifetime / max(frame.sprite.y, 1e-6), 0.0, 1.0);
    let start = frame.sprite.z;
    return clamp((1.0 - age) / max(1.0 - start, 1e-6), 0.0, 1.0);
}

// Vertex vi of the sprites: its particle (sorted entry vi / 6), its corner (sprite units) and
// its world position (m) on the disc facing along right x up.
struct Corner {
    particle: Particle,
    corner: vec2<f32>,
    world: vec3<f32>,
}

fn sprite_corner(vi: u32, right: vec3<f32>, up: vec3<f32>) -> Corner {
    let p = particles[order[vi / 6u]];
    let corner = CORNERS[vi % 6u];
    let world = p.position + (right * corner.x + up * corner.y) * frame.sprite.x;
    return Corner(p, corner, world);
}

// The disc's falloff at a fragment: 1 - r^2 inside (r in sprite units), fragments outside
// discarded.
fn disc_weight(corner: vec2<f32>) -> f32 {
    let r2 = dot(corner, corner);
    if (r2 >= 1.0) {
        discard;
    }
    return 1.0 - r2;
}

@vertex
fn vs_eye(@builtin(vertex_index) vi: u32) -> Sprite {
    let c = sprite_corner(vi, frame.camera_right.xyz, frame.camera_up.xyz);
    let p = c.particle;
    // Lit once per particle at its centre: the light buffer (smoke nearer the sun, drawn in
    // the slices before this one) and the opaque shadow map.
    let uvz = light_uvz(frame, p.position);
    let held = light_buffer_at(frame, light_buffer, linear_sampler, uvz.xy).rgb;
    let transmitted = max(1.0 - held, vec3<f32>(0.0));
    let vis = shadow_visibility(frame, shadow_map, shadow_sampler, p.position, 1);
    let ambient = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, 0.5) * frame.sky_horizon.w;
    let light = transmitted * (frame.light_color.w * vis) + ambient;
    let alpha = frame.smoke_color.w * age_fade(p);
    return Sprite(frame.view_proj * vec4<f32>(c.world, 1.0), c.corner,
                  vec4<f32>(frame.smoke_color.rgb * light, alpha));
}

@fragment
fn fs_eye(v: Sprite) -> @location(0) vec4<f32> {
    let a = v.color.a * disc_weight(v.corner);
    return vec4<f32>(v.color.rgb * a, a);
}

@vertex
fn vs_light(@builtin(vertex_index) vi: u32) -> Sprite {
    let c = sprite_corner(vi, frame.light_right.xyz, frame.light_up.xyz);
    let depth = light_uvz(frame, c.particle.position).z;
    let opacity = frame.color_attenuation.w * age_fade(c.particle);
    return Sprite(frame.light_view_proj * vec4<f32>(c.world, 1.0), c.corner,
                  vec4<f32>(frame.color_attenuation.rgb * opacity, depth));
}

@fragment
fn fs_light(v: Sprite) -> @location(0) vec4<f32> {
    return vec4<f32>(v.color.rgb * disc_weight(v.corner), v.color.a);
}
