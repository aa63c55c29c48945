// The smoke's slices (Green 2012, half-angle slicing). Each slice is drawn twice: first into
// the eye buffer, shaded with the light buffer as the slices before it left it; then into the
// light buffer from the sun, darkening what lies beyond. Particles are camera-facing (or
// sun-facing) sprites, six vertices each, stretched along their motion; sorted entry
// i = vertex_index / 6.
//
// Eye buffer: premultiplied (rgb a, a). Light buffer: rgb = 1 - transmitted light, blended
// (one, one-minus-src); alpha = nearest smoke depth from the sun (light NDC), blended by min.
// The switches of RenderParams are uniform branches (Frame.flags); with all of them off this
// computes exactly what the report's renderer did.
#include "sim/particle.wgsl"
#include "render/frame.wgsl"
#include "render/lighting.wgsl"
#include "render/sprite.wgsl"
#include "render/detail.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> particles: array<Particle>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var light_buffer: texture_2d<f32>;
@group(0) @binding(4) var linear_sampler: sampler;
@group(0) @binding(5) var shadow_map: texture_depth_2d;
@group(0) @binding(6) var shadow_sampler: sampler_comparison;
@group(0) @binding(7) var scene_depth: texture_depth_2d;
@group(0) @binding(8) var noise: texture_3d<f32>;
@group(0) @binding(9) var noise_sampler: sampler;
@group(0) @binding(10) var volume: texture_3d<f32>;
// What this shader branches on: the frame block's storage view (render/frame.wgsl).
@group(0) @binding(15) var<storage, read> switches: Frame;

// Octaves of the multiple-scattering sum (RenderParams.scattering_octaves): a pipeline
// constant, since a loop bounded by a uniform made lavapipe recompile at every draw
// (trace.wgsl).
override SCATTERING_OCTAVES: u32 = 1u;

// Corners of the sprite's two triangles, in sprite units (-1..1).
const CORNERS = array<vec2<f32>, 6>(
    vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
    vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
);

struct Sprite {
    @builtin(position) position: vec4<f32>,
    @location(0) corner: vec2<f32>,  // sprite units, r^2 <= 1 inside the sprite
    @location(1) world: vec3<f32>,   // the fragment's point on the sprite, world m
    // eye: rgb lit at the centre (per-pixel light off), a = opacity or optical depth at the
    // centre; light: rgb opacity or optical depth per channel at the centre, a = light depth
    @location(2) @interpolate(flat) color: vec4<f32>,
    // xyz particle centre world m, w sprite radius m (across its motion)
    @location(3) @interpolate(flat) centre: vec4<f32>,
    // xyz noise-field coordinate of the centre (tiles), w tiles per m
    @location(4) @interpolate(flat) noise_origin: vec4<f32>,
    // the noise's mip level: noise texels per target texel across the sprite, as log2
    @location(5) @interpolate(flat) noise_lod: f32,
    // eye: the particle's albedo (rgb) and emitted light (HDR rgb, particle_look)
    @location(6) @interpolate(flat) albedo: vec3<f32>,
    @location(7) @interpolate(flat) emission: vec3<f32>,
    // The detail's flow (edge_detail): xyz the two cycles' displacements of the field, world
    // m; flow0.w the first cycle's weight, flow1.w the target's texels per m at the particle.
    @location(8) @interpolate(flat) flow0: vec4<f32>,
    @location(9) @interpolate(flat) flow1: vec4<f32>,
}

// Vertex vi of the sprites: its particle (sorted entry vi / 6), its corner (sprite units), its
// world position (m) on the sprite facing along `normal`, with `right` x `up` its axes when
// it does not move; its radius (m) and its opacity factor (sprite_amount over the stretch).
struct Corner {
    particle: Particle,
    slot: u32,
    corner: vec2<f32>,
    world: vec3<f32>,
    radius: f32,
    amount: f32,
}

fn sprite_corner(vi: u32, right: vec3<f32>, up: vec3<f32>, normal: vec3<f32>) -> Corner {
    let slot = order[vi / 6u];
    let p = particles[slot];
    let corner = CORNERS[vi % 6u];
    let growth = sprite_growth(frame, p);
    let radius = frame.sprite_radius * growth;
    var amount = sprite_amount(frame, switches, p, growth);
    var axis_x = right;
    var axis_y = up;
    var stretch = 1.0;
    // Motion blur: the sprite is lengthened by the distance it moves across the view in the
    // shutter time, and its opacity spread over the longer sprite.
    let moved = (p.velocity - normal * dot(p.velocity, normal)) * frame.shutter;
    let distance = length(moved);
    if (distance > 1e-3 * radius) {
        axis_x = moved / distance;
        axis_y = cross(normal, axis_x);
        stretch = 1.0 + 0.5 * distance / radius;
        amount = amount / stretch;
    }
    let world = p.position + (axis_x * (corner.x * stretch) + axis_y * corner.y) * radius;
    return Corner(p, slot, corner, world, radius, amount);
}

fn noise_varying(c: Corner) -> vec4<f32> {
    return vec4<f32>(noise_origin(frame, c.slot, c.particle), frame.noise_scale / c.radius);
}

// Texels of a target `height` texels high, seen through `view_proj`, per m at a sprite.
fn texels_per_m(c: Corner, view_proj: mat4x4<f32>, up: vec3<f32>, height: f32) -> f32 {
    let centre = view_proj * vec4<f32>(c.particle.position, 1.0);
    let top = view_proj * vec4<f32>(c.particle.position + up * c.radius, 1.0);
    let texels = length(top.xy / top.w - centre.xy / centre.w) * 0.5 * height;
    return max(texels, 1e-3) / c.radius;
}

// The noise's mip level for a sprite whose target has `per_m` texels per m: where a target
// texel covers several noise texels, a coarser level, so detail finer than a texel is
// filtered away instead of aliasing into shimmer as the sprite moves.
fn noise_lod(c: Corner, per_m: f32) -> f32 {
    let noise_texels = frame.noise_scale * NOISE_TEXELS;
    return max(log2(noise_texels / (per_m * c.radius)), 0.0);
}

// The detail's flow (detail.wgsl) of a sprite's particle, with the target's texels per m.
fn sprite_flow(c: Corner, per_m: f32) -> array<vec4<f32>, 2> {
    var flow = detail_flow(c.particle.velocity);
    flow[1].w = per_m;
    return flow;
}

// The sprite's density at a fragment (0..1): falloff, then the particle's noise erosion, the
// world-space detail and the sharpening; fragments outside the sprite discarded.
fn sprite_density(v: Sprite) -> f32 {
    let r2 = dot(v.corner, v.corner);
    if (r2 >= 1.0) {
        discard;
    }
    var density = sprite_falloff(switches, r2);
    if (switches.noise_erosion > 0.0) {
        let at = v.noise_origin.xyz + (v.world - v.centre.xyz) * v.noise_origin.w;
        let n = textureSampleLevel(noise, noise_sampler, at, v.noise_lod).r;
        density = sprite_erode(frame, density, n);
    }
    if (switches.edge_detail > 0.0) {
        let n = detail_noise(v.world, v.flow0.xyz, v.flow1.xyz, v.flow0.w, v.flow1.w);
        density = density * detail_keep(n);
    }
    if (switches.edge_sharpness > 1.0) {
        density = min(density * frame.edge_sharpness, 1.0);
    }
    return density;
}

// The part of the fragment's ray through the particle that the eye sees (0..1). Soft
// particles (spherical billboards): the chord through the particle's sphere, clipped by the
// opaque scene and the near plane, over the whole chord, so sprites fade into surfaces
// instead of being cut. Otherwise the report's hard depth test.
fn scene_fraction(v: Sprite) -> f32 {
    let scene = textureLoad(scene_depth, vec2<i32>(v.position.xy), 0);
    if (!has_flag(switches, FLAG_SOFT_PARTICLES)) {
        return select(0.0, 1.0, v.position.z < scene);
    }
    let z_scene = linear_depth(frame, scene);
    let z_centre = dot(v.centre.xyz - frame.camera_pos, frame.camera_forward);
    let r2 = dot(v.corner, v.corner);
    let half_chord = v.centre.w * sqrt(max(1.0 - r2, 0.0));
    let front = max(z_centre - half_chord, frame.near);
    let back = min(z_centre + half_chord, z_scene);
    return clamp((back - front) / max(2.0 * half_chord, 1e-6), 0.0, 1.0);
}

// The shape a fragment of a sprite stands for, seen as its particle's sphere (the form
// techniques): `normal` (unit, world) of the sphere's surface facing the camera, and `chord`,
// the way from the fragment's point on the sprite's plane to the sphere's surface toward the
// sun, in sphere radii (0..2). A particle lit at its centre has neither (normal 0, chord 0).
struct Form {
    normal: vec3<f32>,
    chord: f32,
}

fn sprite_form(v: Sprite) -> Form {
    let r2 = min(dot(v.corner, v.corner), 1.0);
    let normal = v.corner.x * frame.camera_right + v.corner.y * frame.camera_up
        - sqrt(1.0 - r2) * frame.camera_forward;
    let radius = max(v.centre.w, 1e-6);
    var p = (v.world - v.centre.xyz) / radius;
    p = p / max(length(p), 1.0);  // a stretched sprite's ends: on the sphere's rim
    let along = dot(p, frame.light_dir);
    let chord = -along + sqrt(max(along * along - dot(p, p) + 1.0, 0.0));
    return Form(normal, chord);
}

// Light reaching a point of the smoke and scattered toward the eye (rgb, HDR, before the
// smoke's albedo): sunlight through the smoke nearer the sun (light buffer) and past the
// opaque scene (shadow map), weighted by the phase function and summed over the scattering
// octaves; plus the sky's light through the smoke around it. `own`: the particle's optical
// depth toward the sun within its own sphere (self_shadow; 0 without), which the light buffer
// cannot hold (a slice does not shadow itself). `form.normal.y` turns the sky light toward
// the sky above and the ground's bounce below (sky_from_above). `glow`: the particle's own
// emitted light (HDR rgb): a glowing particle is part of the fire's light, not lit by it, so
// the fire lights it the less the more it glows.
fn smoke_light(world: vec3<f32>, form: Form, own: f32, glow: vec3<f32>) -> vec3<f32> {
    let uvz = light_uvz(frame, world);
    let held = light_buffer_at(frame, light_buffer, linear_sampler, uvz.xy).rgb;
    var transmitted = max(1.0 - held, vec3<f32>(0.0));
    if (switches.self_shadow > 0.0) {
        transmitted = transmitted * exp(-own * frame.extinction_tint);
    }
    let vis = shadow_visibility(frame, shadow_map, shadow_sampler, world, 1);
    let sky = sky_visibility(frame, switches, volume, linear_sampler, world);
    var ambient = mix(frame.sky_horizon, frame.sky_zenith, 0.5) * frame.ambient;
    if (has_flag(switches, FLAG_SKY_FROM_ABOVE)) {
        // The sky over the hemisphere the normal faces (zenith-blue facing up, the horizon's
        // colour sideways), the sunlit ground's bounce under it.
        let up = 0.5 + 0.5 * form.normal.y;
        let bounce = frame.ground_color * (frame.light_color * (frame.sun_intensity
            * max(frame.light_dir.y, 0.0)) + ambient);
        ambient = mix(frame.sky_horizon, frame.sky_zenith, up) * (frame.ambient * up)
            + bounce * (1.0 - up);
    }
    let cos_theta = dot(frame.light_dir, normalize(world - frame.camera_pos));
    var sun = transmitted * smoke_phase(frame, cos_theta, 1.0);
    if (SCATTERING_OCTAVES > 1u) {
        // Octave i: weight a^i (a = scattering_weight), extinction 1/2^i (transmittance^(1/2^i)),
        // asymmetry 1/2^i; normalised, so thin smoke keeps its single-scattering brightness.
        let color = max(frame.light_color, vec3<f32>(1e-4));
        let smoke = clamp(transmitted / color, vec3<f32>(1e-6), vec3<f32>(1.0));
        var sum = sun / color;
        var weight = 1.0;
        var total = 1.0;
        var scale = 1.0;
        for (var i = 1u; i < SCATTERING_OCTAVES; i = i + 1u) {
            weight = weight * frame.scattering_weight;
            scale = scale * 0.5;
            total = total + weight;
            sum = sum + weight * pow(smoke, vec3<f32>(scale)) * smoke_phase(frame, cos_theta,
                                                                            scale);
        }
        sun = color * sum / total;
    }
    if (switches.powder > 0.0) {
        // Beer-powder (Schneider 2015): light just inside smoke facing the sun has not yet been
        // scattered up to its full strength: 1 - exp(-2 d) at optical depth d toward the sun,
        // fading out toward the sun, where the forward lobe dominates.
        let color = max(dot(frame.light_color, vec3<f32>(1.0 / 3.0)), 1e-4);
        let d = -log(max(dot(transmitted, vec3<f32>(1.0 / 3.0)) / color, 1e-6));
        let away = frame.powder * (0.5 - 0.5 * cos_theta);
        sun = sun * mix(1.0, 1.0 - exp(-2.0 * d), away);
    }
    var light = sun * (frame.sun_intensity * vis) + ambient * sky;
    if (switches.fire_count > 0u) {
        let full = max(frame.fire_brightness * frame.sun_intensity, 1e-6);
        let part = 1.0 - clamp(dot(glow, vec3<f32>(0.2126, 0.7152, 0.0722)) / full, 0.0, 1.0);
        light = light + fire_irradiance(frame, switches, world, vec3<f32>(0.0)) * part;
    }
    return light;
}

@vertex
fn vs_eye(@builtin(vertex_index) vi: u32) -> Sprite {
    let c = sprite_corner(vi, frame.camera_right, frame.camera_up,
                          frame.camera_forward);
    let p = c.particle;
    let look = particle_look(frame, switches, p);
    var opacity = frame.sprite_alpha * c.amount;
    if (has_flag(switches, FLAG_UNIFIED_EXTINCTION)) {
        opacity = frame.extinction * c.amount;  // optical depth at the centre
    }
    opacity = opacity * look.extinction;
    var rgb = vec3<f32>(0.0);
    if (!has_flag(switches, FLAG_PER_PIXEL_LIGHT)) {
        // Lit once, at the centre.
        rgb = look.albedo * smoke_light(p.position, Form(vec3<f32>(0.0), 0.0), 0.0,
                                        look.emission);
    }
    let per_m = texels_per_m(c, frame.view_proj, frame.camera_up, frame.eye_height);
    let flow = sprite_flow(c, per_m);
    return Sprite(frame.view_proj * vec4<f32>(c.world, 1.0), c.corner, c.world,
                  vec4<f32>(rgb, opacity), vec4<f32>(p.position, c.radius), noise_varying(c),
                  noise_lod(c, per_m), look.albedo, look.emission, flow[0], flow[1]);
}

// A sprite's fragment in the eye buffer: premultiplied (rgb a, a).
fn eye_fragment(v: Sprite) -> vec4<f32> {
    let density = sprite_density(v);
    let seen = scene_fraction(v);
    if (seen <= 0.0) {
        discard;
    }
    var a = v.color.a * density * seen;
    if (has_flag(switches, FLAG_UNIFIED_EXTINCTION)) {
        a = 1.0 - exp(-a);
    } else {
        a = min(a, 1.0);  // an opacity past 1 (a dense material, a large particle) is 1
    }
    var rgb = v.color.rgb;
    if (has_flag(switches, FLAG_PER_PIXEL_LIGHT)) {
        var form = Form(vec3<f32>(0.0), 0.0);
        var own = 0.0;
        if (switches.self_shadow > 0.0 || has_flag(switches, FLAG_SKY_FROM_ABOVE)) {
            form = sprite_form(v);
            // The particle's optical depth at its centre spread over its diameter, along the
            // chord to its surface, times its own erosion at the fragment.
            var tau = v.color.a;
            if (!has_flag(switches, FLAG_UNIFIED_EXTINCTION)) {
                tau = -log(1.0 - min(tau, 0.99));
            }
            own = frame.self_shadow * tau * density * 0.5 * form.chord;
        }
        rgb = v.albedo * smoke_light(v.world, form, own, v.emission);
    }
    // The light the particle emits (fire) comes through its own opacity too.
    return vec4<f32>((rgb + v.emission) * a, a);
}

@fragment
fn fs_eye(v: Sprite) -> @location(0) vec4<f32> {
    return eye_fragment(v);
}

// With RenderParams.fine_edge, the eye pass also writes where the smoke it draws is, blended
// as its colour is (so it ends as the mean over what the eye sees, weighted as the colour
// is): its view depth (m) times the opacity, and the opacity (g, b unused). The composite
// puts the detail finer than the eye buffer back there.
struct EyeFine {
    @location(0) color: vec4<f32>,
    @location(1) place: vec4<f32>,
}

@fragment
fn fs_eye_fine(v: Sprite) -> EyeFine {
    let color = eye_fragment(v);
    let depth = dot(v.world - frame.camera_pos, frame.camera_forward);
    return EyeFine(color, vec4<f32>(depth, 0.0, 0.0, 1.0) * color.a);
}

@vertex
fn vs_light(@builtin(vertex_index) vi: u32) -> Sprite {
    let c = sprite_corner(vi, frame.light_right, frame.light_up, -frame.light_dir);
    let depth = light_uvz(frame, c.particle.position).z;
    let look = particle_look(frame, switches, c.particle);
    var rgb = frame.color_attenuation * (frame.shadow_alpha * c.amount);
    if (has_flag(switches, FLAG_UNIFIED_EXTINCTION)) {
        // The eye's extinction, per channel times the (near grey) tint.
        rgb = frame.extinction_tint * (frame.extinction * c.amount);
    }
    rgb = rgb * look.extinction;
    let per_m = texels_per_m(c, frame.light_view_proj, frame.light_up, frame.light_buffer_size);
    let flow = sprite_flow(c, per_m);
    return Sprite(frame.light_view_proj * vec4<f32>(c.world, 1.0), c.corner, c.world,
                  vec4<f32>(rgb, depth), vec4<f32>(c.particle.position, c.radius),
                  noise_varying(c), noise_lod(c, per_m), look.albedo, vec3<f32>(0.0), flow[0],
                  flow[1]);
}

@fragment
fn fs_light(v: Sprite) -> @location(0) vec4<f32> {
    let density = sprite_density(v);
    var rgb = v.color.rgb * density;
    if (has_flag(switches, FLAG_UNIFIED_EXTINCTION)) {
        rgb = 1.0 - exp(-rgb);
    } else {
        rgb = min(rgb, vec3<f32>(1.0));
    }
    return vec4<f32>(rgb, v.color.a);
}
