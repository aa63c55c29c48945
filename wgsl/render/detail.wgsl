// The smoke's world-space detail (RenderParams.edge_detail): one 3D noise field that every
// sprite samples where its fragment lies (slices.wgsl), and the composite samples again at
// the output's pixels where the eye buffer is smaller (RenderParams.fine_edge). Needs
// render/frame.wgsl and the module's `noise` (the tile, with its mips) and `noise_sampler`.

// Texels along a side of the noise tile's finest level (noise.NOISE_SIZE, set by the pass).
override NOISE_TEXELS: f32 = 64.0;
// Octaves of the detail noise (RenderParams.detail_octaves).
override DETAIL_OCTAVES: u32 = 1u;
// Each octave's tile over the one before: not a whole number, so the octaves' texels never
// line up.
const DETAIL_LACUNARITY: f32 = 2.93;
// Half the width of the detail's cut, in the noise's values (spread 0..1).
const DETAIL_EDGE: f32 = 0.2;
// The detail's stretch along the flow per m/s of a particle's speed (at most 3 times).
const DETAIL_STRETCH: f32 = 1.0;

fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    return select(vec3<f32>(0.0), v * inverseSqrt(l2), l2 > 0.0);
}

// How the field is displaced at a particle: it follows the particle's velocity (world m/s)
// over two cycles of detail_period, half a period apart, each restarting while its weight is
// 0. Returns (the first cycle's displacement m, its weight) and (the second's, unused).
fn detail_flow(velocity: vec3<f32>) -> array<vec4<f32>, 2> {
    let phase = frame.detail_phase;
    let other = fract(phase + 0.5);
    let weight = 1.0 - abs(2.0 * phase - 1.0);
    let v = velocity * frame.detail_period;
    return array<vec4<f32>, 2>(vec4<f32>(v * phase, weight), vec4<f32>(v * other, 0.0));
}

// The detail noise at world point `at` (0..1, spread about as one tile's values): the fBm of
// DETAIL_OCTAVES octaves of the tile, drawn out along the flow by up to 3 times, each flow
// cycle sampled at its own displacement and the two blended by `weight`; the sum rescaled
// about 0.5 by its amplitudes' rms, so the blend keeps the contrast. Each octave's mip level matches its texels to a target with `per_m`
// texels per m there, so detail finer than a texel is filtered away, not aliased.
fn detail_noise(at: vec3<f32>, shift0: vec3<f32>, shift1: vec3<f32>, weight: f32,
                per_m: f32) -> f32 {
    // Stretched along the flow: the field's features drawn out along the particle's motion,
    // into wisps rather than islands. The cycles' displacements differ by half a period's
    // travel, whatever the phase: the velocity's direction and its speed.
    let half = shift0 - shift1;
    let half2 = dot(half, half);
    var squeeze = vec3<f32>(0.0);
    if (half2 > 1e-12) {
        let speed = 2.0 * sqrt(half2) / max(frame.detail_period, 1e-6);
        let stretch = 1.0 + min(speed * DETAIL_STRETCH, 2.0);
        squeeze = half * inverseSqrt(half2) * (1.0 - 1.0 / stretch);
    }
    // Each cycle's point in the field, drawn out (the same for every octave).
    let along = normalize_or_zero(squeeze);
    let p0 = at - shift0;
    let p1 = at - shift1;
    let q0 = p0 - squeeze * dot(p0, along);
    let q1 = p1 - squeeze * dot(p1, along);
    var tiles = frame.detail_tiles;
    var amp = 1.0;
    var sum = 0.0;
    var total = 0.0;
    var squares = 0.0;
    for (var k = 0u; k < DETAIL_OCTAVES; k = k + 1u) {
        let lod = max(log2(NOISE_TEXELS * tiles / max(per_m, 1e-6)), 0.0);
        let a = textureSampleLevel(noise, noise_sampler, q0 * tiles, lod).r;
        // The second cycle reads another part of the tile, so the two are independent.
        let b = textureSampleLevel(noise, noise_sampler, q1 * tiles + vec3<f32>(0.5), lod).r;
        sum = sum + amp * mix(b, a, weight);
        total = total + amp;
        squares = squares + amp * amp;
        amp = amp * 0.5;
        tiles = tiles * DETAIL_LACUNARITY;
    }
    let spread = inverseSqrt(squares * (weight * weight + (1.0 - weight) * (1.0 - weight)));
    return clamp(0.5 + (sum - 0.5 * total) * spread, 0.0, 1.0);
}

// The part of the smoke's density the detail keeps at noise value n: cut away where n is
// above 1 - edge_detail, with a soft edge DETAIL_EDGE wide, and what is left denser by the
// part cut, so the smoke keeps its optical depth on average.
fn detail_keep(n: f32) -> f32 {
    let e = frame.edge_detail;
    return smoothstep(e - DETAIL_EDGE, e + DETAIL_EDGE, 1.0 - n) / (1.0 - e);
}
