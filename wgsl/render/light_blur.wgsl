// The light buffer blurred after a slice's light pass (RenderParams.light_blur), as NVIDIA's
// smokeParticles can: blurring after every slice widens a shadow's penumbra with its depth into
// the smoke, where one blur at the end would soften all of it alike. 3 x 3 bilinear taps
// `radius` texels apart with weights (1 2 1) x (1 2 1) / 16; the alpha channel (the nearest
// smoke depth from the sun) takes the taps' minimum, so the shadow spread outward keeps the
// depth that gates it (lighting.wgsl: smoke_transmittance).
#include "render/frame.wgsl"
#include "render/fullscreen.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var light_buffer: texture_2d<f32>;
@group(0) @binding(2) var linear_sampler: sampler;

@fragment
fn fs_blur(v: Fullscreen) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(light_buffer));
    let uv = v.position.xy / size;
    let spacing = frame.light_blur / size;
    var rgb = vec3<f32>(0.0);
    var depth = 1.0;
    for (var y = -1; y <= 1; y = y + 1) {
        for (var x = -1; x <= 1; x = x + 1) {
            let w = f32((2 - abs(x)) * (2 - abs(y))) / 16.0;
            let offset = vec2<f32>(f32(x), f32(y)) * spacing;
            let texel = textureSampleLevel(light_buffer, linear_sampler, uv + offset, 0.0);
            rgb = rgb + w * texel.rgb;
            depth = min(depth, texel.a);
        }
    }
    return vec4<f32>(rgb, depth);
}
