// What a particle's sprite looks like, shared by the slices (eye and light passes) and the
// smoke volume's splat, so the three agree on every particle's size and opacity.
// Needs sim/particle.wgsl and render/frame.wgsl.

// Opacity factor of a particle by age: 1 until fade_start of its life, then linear to 0.
fn age_fade(frame: Frame, p: Particle) -> f32 {
    let age = clamp(1.0 - p.lifetime / max(frame.lifetime, 1e-6), 0.0, 1.0);
    let start = frame.fade_start;
    return clamp((1.0 - age) / max(1.0 - start, 1e-6), 0.0, 1.0);
}

// Sprite radius over the newborn radius: 1 + growth * age / lifetime (RenderParams.sprite_growth).
fn sprite_growth(frame: Frame, p: Particle) -> f32 {
    return 1.0 + frame.sprite_growth * clamp(p.age / max(frame.lifetime, 1e-6), 0.0, 1.0);
}

// How much of a newborn particle's opacity a particle has, before its sprite's falloff: the
// fades at both ends of life and below an open box's top (where the simulation removes it),
// the fade of a particle with few neighbours, the simulation's smoke amount, and the
// growth's spreading (the same smoke over a larger sprite: 1 / growth^2), and the particle's
// share of the smoke (Frame.particle_opacity: its rest volume per sprite area, 1 for the
// default particle, 1 / r at SimParams.resolution r). Off switches skip their factor, so the
// report's look computes exactly what the report computed.
fn sprite_amount(frame: Frame, switches: Frame, p: Particle, growth: f32) -> f32 {
    var amount = age_fade(frame, p) * frame.particle_opacity;
    let fade_in = frame.fade_in;
    if (switches.fade_in > 0.0) {
        amount = amount * clamp(p.age / fade_in, 0.0, 1.0);
    }
    let band = frame.top_fade;
    if (switches.top_fade > 0.0) {
        amount = amount * clamp((frame.release_top - p.position.y) / band, 0.0, 1.0);
    }
    // A particle alone has its kernel's self term as its density: it stands for a wisp
    // thinner than the simulation resolves, and drawn whole it would be a ball beside the
    // plume. Its opacity fades in with the neighbours' share of its density. A density of 0
    // (a state set from outside and not yet stepped) is not known: no fade.
    let lone = frame.lone_fade;
    if (switches.lone_fade > 0.0 && switches.lone_density > 0.0 && p.density > 0.0) {
        let x = clamp((p.density / frame.lone_density - 1.0) / lone, 0.0, 1.0);
        amount = amount * x * x * (3.0 - 2.0 * x);
    }
    if (has_flag(switches, FLAG_SMOKE_AMOUNT)) {
        amount = amount * clamp(p.smoke, 0.0, 1.0);
    }
    if (growth != 1.0) {
        amount = amount / (growth * growth);
    }
    return amount;
}

// The falloff of opacity across a sprite at r^2 (sprite units): (1 - r^2)^2, whose slope is 0
// at the rim, or the report's 1 - r^2.
fn sprite_falloff(switches: Frame, r2: f32) -> f32 {
    let d = max(1.0 - r2, 0.0);
    if (has_flag(switches, FLAG_SMOOTH_FALLOFF)) {
        return d * d;
    }
    return d;
}

// Noise erosion (RenderParams.noise_erosion = e): where the noise n (0..1, evenly spread) is
// low, the thin parts of the sprite are cut away: density - e (1 - n), rescaled so a sprite's
// centre stays at 1, through a smoothstep so the cut edges have no kink either.
fn sprite_erode(frame: Frame, density: f32, n: f32) -> f32 {
    let e = frame.noise_erosion;
    let cut = e * (1.0 - n);
    let d = clamp((density - cut) / max(1.0 - cut, 1e-3), 0.0, 1.0);
    return d * d * (3.0 - 2.0 * d);
}

// What a particle is made of (RenderParams.materials; Frame.materials, fire_temperature,
// fire_brightness): its albedo, its extinction over the smoke's, and the light it emits (HDR
// rgb, before its opacity). A fire particle glows while hot, from deep red to yellow with its
// temperature (heat h = T' / fire temperature), at a radiance rising as h^4 (Stefan-Boltzmann),
// and is thinner while it glows; cool, it is soot.
struct ParticleLook {
    albedo: vec3<f32>,
    extinction: f32,
    emission: vec3<f32>,
}

fn particle_look(frame: Frame, switches: Frame, p: Particle) -> ParticleLook {
    if (!has_flag(switches, FLAG_MATERIALS)) {
        return ParticleLook(frame.smoke_color, 1.0, vec3<f32>(0.0));
    }
    let m = frame.materials[min(p.material, 3u)];
    var look = ParticleLook(m.rgb, m.w, vec3<f32>(0.0));
    if (p.material == 3u) {
        let h = clamp(p.temperature / max(frame.fire_temperature, 1e-3), 0.0, 1.5);
        // Deep red (h 0.4), orange (0.7), yellow (1): a blackbody's colours from about 1000 K
        // to 1800 K, kept short of white so a flame still reads as one.
        let colour = vec3<f32>(clamp(2.0 * h, 0.0, 1.0),
                               0.7 * pow(clamp((h - 0.25) / 0.75, 0.0, 1.0), 1.5),
                               0.3 * pow(clamp((h - 0.5) / 0.5, 0.0, 1.0), 2.0));
        let glow = h * h * h * h;
        look.emission = colour * (frame.fire_brightness * frame.sun_intensity * glow);
        look.extinction = mix(m.w, FIRE_EXTINCTION, clamp(h * 1.5, 0.0, 1.0));
    }
    return look;
}

// A well-mixed 32-bit hash (PCG), for per-particle constants.
fn pcg_hash(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn hash3(n: u32) -> vec3<f32> {
    let a = pcg_hash(n);
    let b = pcg_hash(a);
    let c = pcg_hash(b);
    return vec3<f32>(f32(a >> 8u), f32(b >> 8u), f32(c >> 8u)) / 16777216.0;
}

// The noise-field coordinate (noise tiles) of a particle's centre: a random place in the tile
// for each slot, drifting with age along a random direction so the wisps evolve.
fn noise_origin(frame: Frame, slot: u32, p: Particle) -> vec3<f32> {
    let drift = hash3(slot ^ 0x9e3779b9u) * 2.0 - 1.0;
    return hash3(slot) + drift * (frame.noise_speed * p.age);
}
