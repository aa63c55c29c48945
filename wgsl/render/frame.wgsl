// The renderer's per-frame block, shared by every render pass. Numpy twin: FRAME_DTYPE in
// pywgsmoke/render/frame.py (tests/test_render_units.py checks the layout).
//
// Two views of one buffer: the passes read its values from `var<uniform> frame` (binding 0),
// and what they branch on from `var<storage, read> switches` (binding 15). Mesa 22's lavapipe
// inlines uniform-buffer values a shader branches on and compiles the shader again each time
// the buffer is bound, keeping every copy: the eye slices' pipeline, bound once a slice, grew
// the process by 0.35 MB and took 3 ms more a slice. Storage it does not inline, but loads per
// lane where it broadcasts a uniform, so the values stay uniform. A helper's `switches: Frame`
// parameter is what it branches on.
//
// Spaces: world (m, +Y up); eye clip (view_proj); light clip (light_view_proj, orthographic
// along -light_dir, NDC depth 0 nearest the sun); texture uv (0..1, +Y down).

const MAX_SPHERES: u32 = 16u;

struct Frame {
    view_proj: mat4x4<f32>,           // world -> eye clip
    inv_view_proj: mat4x4<f32>,       // eye clip -> world
    light_view_proj: mat4x4<f32>,     // world -> light clip
    inv_light_view_proj: mat4x4<f32>, // light clip -> world
    camera_pos: vec4<f32>,            // xyz world m
    camera_right: vec4<f32>,          // xyz unit, world: eye sprites' x axis
    camera_up: vec4<f32>,             // xyz unit, world: eye sprites' y axis
    light_right: vec4<f32>,           // xyz unit, world: light sprites' x axis
    light_up: vec4<f32>,              // xyz unit, world: light sprites' y axis
    light_dir: vec4<f32>,             // xyz unit TOWARD the sun; w = cos(sun angular radius)
    light_color: vec4<f32>,           // rgb 0..1; w = sun intensity (HDR scale)
    // xyz slice axis, drawing order = ascending dot; w = 1 front to back
    half_vector: vec4<f32>,
    sky_zenith: vec4<f32>,            // rgb; w = sun disc radiance
    sky_horizon: vec4<f32>,           // rgb; w = ambient strength
    ground_color: vec4<f32>,          // rgb albedo
    wall_color: vec4<f32>,            // rgb albedo
    sphere_color: vec4<f32>,          // rgb albedo
    smoke_color: vec4<f32>,           // rgb albedo; w = sprite alpha
    color_attenuation: vec4<f32>,     // rgb; w = shadow alpha
    box_min: vec4<f32>,               // xyz world m
    box_max: vec4<f32>,               // xyz world m
    // x radius m, y lifetime s, z fade start, w smoke depth ramp (light NDC)
    sprite: vec4<f32>,
    viewport: vec4<f32>,              // xy eye target px, zw light buffer px
    shafts: vec4<f32>,                // density, weight, decay, exposure
    sun_screen: vec4<f32>,            // xy sun uv (+Y down), z shaft visibility 0..1, w shadow bias
    counts: vec4<u32>,                // y slices, z capacity (x, w unused: pipeline constants)
    flags: vec4<u32>,                 // x technique bits (FLAG_*, frame.py)
    camera_forward: vec4<f32>,        // xyz unit view direction, world; w near plane m
    eye_viewport: vec4<f32>,          // xy eye buffer px, z far plane m
    // x sprite growth, y fade-in s, z noise erosion, w noise periods per sprite radius
    sprite_look: vec4<f32>,
    // x noise drift (periods/s), y shutter s, z extinction of a newborn particle's centre,
    // w light-buffer blur radius (texels)
    sprite_motion: vec4<f32>,
    phase: vec4<f32>,                 // x g, y back lobe g, z back lobe weight
    extinction_tint: vec4<f32>,       // rgb per-channel factor of the light's extinction;
                                      // w falloff's cover of the disc (1/3 or 1/2)
    volume_min: vec4<f32>,            // xyz smoke volume origin world m, w cell size m
    volume_dims: vec4<f32>,           // xyz cells
    haze: vec4<f32>,                  // x air scattering 1/m, y its phase g
    fades: vec4<f32>,                 // x band below an open box's top where sprites fade, m;
                                      // y distance where the ground's aerial fog starts, m;
                                      // z lone_fade; w a lone particle's density kg/m^3
                                      // (0: unknown)
    // Per particle material (params.MATERIALS: smoke, steam, soot, fire): rgb albedo, w its
    // extinction over the smoke's
    materials: array<vec4<f32>, 4>,
    // x temperature (K above ambient) of a fully glowing fire particle, y the glow's HDR
    // radiance there, z the extinction of a glowing particle over the smoke's
    fire: vec4<f32>,
    spheres: array<vec4<f32>, 16>,    // xyz centre world m, w radius m
}

// World position -> light clip (ortho: w = 1), then uv (+Y down) and depth 0..1.
fn light_uvz(frame: Frame, world: vec3<f32>) -> vec3<f32> {
    let clip = frame.light_view_proj * vec4<f32>(world, 1.0);
    return vec3<f32>(clip.x * 0.5 + 0.5, 0.5 - clip.y * 0.5, clip.z);
}

fn inside_unit_square(uv: vec2<f32>) -> bool {
    return all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0));
}

// Technique bits of Frame.flags.x (their twins are FLAG_* in frame.py).
const FLAG_SMOOTH_FALLOFF: u32 = 1u;
const FLAG_SMOKE_AMOUNT: u32 = 2u;
const FLAG_SOFT_PARTICLES: u32 = 4u;
const FLAG_UNIFIED_EXTINCTION: u32 = 8u;
const FLAG_PER_PIXEL_LIGHT: u32 = 16u;
const FLAG_AMBIENT_OCCLUSION: u32 = 32u;
const FLAG_DEPTH_UPSAMPLE: u32 = 64u;
const FLAG_GROUND_TILES: u32 = 128u;
const FLAG_SHAFTS_MARCH: u32 = 256u;
const FLAG_SHAFTS_RADIAL: u32 = 512u;
const FLAG_MATERIALS: u32 = 1024u;

fn has_flag(switches: Frame, bit: u32) -> bool {
    return (switches.flags.x & bit) != 0u;
}

// Eye NDC depth (0 near .. 1 far, perspectiveRH_ZO) -> view depth along camera_forward, m.
fn linear_depth(frame: Frame, ndc_depth: f32) -> f32 {
    let near = frame.camera_forward.w;
    let far = frame.eye_viewport.z;
    return near * far / (far - ndc_depth * (far - near));
}

// The smoke volume's texture coordinate (0..1 per axis) of a world point.
fn volume_uvw(frame: Frame, world: vec3<f32>) -> vec3<f32> {
    return (world - frame.volume_min.xyz) / (frame.volume_min.w * frame.volume_dims.xyz);
}
