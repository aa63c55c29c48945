// The fire's light (RenderParams.fire_light): the glowing particles reduced on the GPU, every
// frame, into at most MAX_FIRE_LIGHTS point lights that the opaque scene and the smoke are lit
// by (lighting.wgsl, fire_irradiance). Each glowing particle joins the light of the nearest
// fire anchor (Frame.fire_anchors: the scene's fire emitters, or one anchor for a source with
// none). partials: each workgroup sums its particles per light (FireSum); total: one workgroup
// sums the partials and writes the lights, which the renderer copies into the frame block's
// fire_lights before anything reads them. No atomics: float sums, the same every run.
#include "sim/particle.wgsl"
#include "render/frame.wgsl"
#include "render/sprite.wgsl"
#include "render/lighting.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(15) var<storage, read> switches: Frame;
@group(0) @binding(1) var<storage, read> particles: array<Particle>;
@group(0) @binding(2) var<storage, read_write> partials: array<FireSum>;
@group(0) @binding(3) var<storage, read> partial_sums: array<FireSum>;
@group(0) @binding(4) var<storage, read_write> lights: array<FireLight>;
@group(0) @binding(5) var volume: texture_3d<f32>;
@group(0) @binding(6) var linear_sampler: sampler;

const GROUP: u32 = 64u;
const PI: f32 = 3.14159265;

var<workgroup> sums: array<FireSum, GROUP>;

fn luminance(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}

fn empty() -> FireSum {
    return FireSum(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
}

fn add(a: FireSum, b: FireSum) -> FireSum {
    return FireSum(a.moment + b.moment, a.light + b.light, a.area + b.area);
}

// A particle's share of its light: its emitted radiance (HDR) over the opaque part of its sprite
// (radius^2 pi, times its opacity at the centre and the part of the disc its falloff covers)
// is its radiant intensity, times the part of it that gets out of the smoke around it (the
// smoke volume's sky visibility there, with ambient occlusion on: a particle deep in a
// fireball lights the fireball, not the ground); its place relative to the anchor, weighted
// by the luminance. Which light takes it: `Share.light` (the nearest anchor's).
struct Share {
    sum: FireSum,
    light: u32,
}

fn contribution(slot: u32) -> Share {
    let none = Share(empty(), 0u);
    if (slot >= frame.capacity) {
        return none;
    }
    let p = particles[slot];
    if (!(p.lifetime > 0.0) || p.material != 3u) {
        return none;
    }
    let look = particle_look(frame, switches, p);
    let power = luminance(look.emission);
    if (!(power > 0.0)) {
        return none;
    }
    // The nearest anchor takes it.
    var nearest = 0u;
    var best = 1e30;
    for (var j = 0u; j < frame.fire_count; j = j + 1u) {
        let d = p.position - frame.fire_anchors[j].xyz;
        let d2 = dot(d, d);
        if (d2 < best) {
            best = d2;
            nearest = j;
        }
    }
    let growth = sprite_growth(frame, p);
    let radius = frame.sprite_radius * growth;
    let tau = frame.extinction * sprite_amount(frame, switches, p, growth) * look.extinction;
    let escape = sky_visibility(frame, switches, volume, linear_sampler, p.position);
    let area = PI * radius * radius * frame.falloff_cover * (1.0 - exp(-tau)) * escape;
    let x = p.position - frame.fire_anchors[nearest].xyz;
    let w = power * area;
    return Share(FireSum(vec4<f32>(x * w, dot(x, x) * w), vec4<f32>(look.emission * area, w),
                         vec4<f32>(area, 0.0, 0.0, 0.0)), nearest);
}

// Tree sum of the workgroup's `sums` into sums[0].
fn reduce(local: u32) {
    for (var stride = GROUP / 2u; stride > 0u; stride = stride / 2u) {
        workgroupBarrier();
        if (local < stride) {
            sums[local] = add(sums[local], sums[local + stride]);
        }
    }
    workgroupBarrier();
}

// partials[k * groups + workgroup]: the workgroup's particles' sums for light k.
@compute @workgroup_size(64)
fn partial(@builtin(global_invocation_id) gid: vec3<u32>,
           @builtin(local_invocation_index) local: u32,
           @builtin(workgroup_id) wid: vec3<u32>,
           @builtin(num_workgroups) groups: vec3<u32>) {
    // Each particle is looked at once; each light's sum takes the particles it owns.
    let mine = contribution(gid.x);
    for (var k = 0u; k < frame.fire_count; k = k + 1u) {
        sums[local] = empty();
        if (mine.light == k) {
            sums[local] = mine.sum;
        }
        reduce(local);
        if (local == 0u) {
            partials[k * groups.x + wid.x] = sums[0];
        }
    }
}

// One workgroup: light k from the sum of its `count` partials. Its intensity is the thin
// sum's (each particle seen whole), held to what its silhouette can emit where the glow
// overlaps itself (a disc of twice the spread: a dense fireball is as bright as its face);
// the spread softens the light's falloff near it.
@compute @workgroup_size(64)
fn total(@builtin(local_invocation_index) local: u32) {
    let count = arrayLength(&partial_sums) / MAX_FIRE_LIGHTS;
    for (var k = 0u; k < MAX_FIRE_LIGHTS; k = k + 1u) {
        var s = empty();
        if (k < frame.fire_count) {
            for (var i = local; i < count; i = i + GROUP) {
                s = add(s, partial_sums[k * count + i]);
            }
        }
        sums[local] = s;
        reduce(local);
        if (local == 0u) {
            let t = sums[0];
            var light = FireLight(frame.fire_anchors[k].xyz, 0.0, vec3<f32>(0.0), 0.0);
            if (t.light.w > 0.0) {
                let mean = t.moment.xyz / t.light.w;
                let spread = sqrt(max(t.moment.w / t.light.w - dot(mean, mean), 0.0));
                let silhouette = PI * 4.0 * max(spread * spread, 1e-6);
                let held = min(1.0, silhouette / max(t.area.x, 1e-12));
                let intensity = t.light.rgb * (held * frame.fire_light);
                light = FireLight(frame.fire_anchors[k].xyz + mean, spread, intensity,
                                  luminance(intensity));
            }
            lights[k] = light;
        }
        workgroupBarrier();
    }
}
