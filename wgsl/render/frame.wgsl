// The renderer's per-frame uniform block, shared by every render pass. Numpy twin:
// FRAME_DTYPE in pywgsmoke/render/frame.py (tests/test_render_units.py checks the layout).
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
