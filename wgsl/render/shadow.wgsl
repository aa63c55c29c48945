// Shadow map of the opaque scene from the sun: one ray per texel along the sun's rays, the
// depth written is the hit's light NDC depth (0 nearest the sun, 1 = nothing there).
#include "render/frame.wgsl"
#include "render/trace.wgsl"
#include "render/fullscreen.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;

@fragment
fn fs_shadow(v: Fullscreen) -> @builtin(frag_depth) f32 {
    let ray = ndc_ray(frame.inv_light_view_proj, v.ndc);
    let hit = trace_scene(frame, ray[0], ray[1], false);
    if (hit.t >= NO_HIT) {
        return 1.0;
    }
    return clamp(light_uvz(frame, ray[0] + hit.t * ray[1]).z, 0.0, 1.0);
}
