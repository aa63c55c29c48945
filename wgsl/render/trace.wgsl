// Ray casting against the opaque scene: the ground plane (the box's floor, extended, where the
// floor is a wall), the box's side walls that are walls as a cut-away case, and the spheres. Every opaque pass (shadow map, eye depth,
// shading, shaft occlusion) casts its rays through this one function, so they agree exactly.
//
// Needs frame.wgsl. World space, m.

const MAT_SKY: u32 = 0u;
const MAT_GROUND: u32 = 1u;
const MAT_WALL: u32 = 2u;
const MAT_SPHERE: u32 = 3u;

// Spheres in the scene (at most MAX_SPHERES), a pipeline constant that the passes set from
// the scene: a loop bounded by a uniform-buffer value made lavapipe (Mesa 22) recompile the
// shader with the value inlined at every draw (docs/benchmarks.md, Decisions).
override SCENE_SPHERES: u32 = 0u;

const NO_HIT: f32 = 1e30;
// The ground ends this far (m) from the box centre; beyond it the sky shows below the horizon.
const GROUND_EXTENT: f32 = 40.0;

struct Hit {
    t: f32,              // ray parameter (distance along a unit direction), NO_HIT when missed
    normal: vec3<f32>,   // unit, world, facing the ray
    material: u32,
}

// A wall on the plane p[axis] = plane, inward normal `inward` (unit axis vector). It is seen
// only from inside the box (dot(dir, inward) < 0): walls between the eye and the interior are
// cut away, so the smoke stays visible.
fn wall_hit(frame: Frame, o: vec3<f32>, d: vec3<f32>, axis: u32, plane: f32, inward: vec3<f32>,
            face: u32, best: Hit) -> Hit {
    let denom = dot(d, inward);
    if (denom >= -1e-7 || (frame.walls & (1u << face)) == 0u) {
        return best;
    }
    let t = (plane - o[axis]) / d[axis];
    if (t <= 0.0 || t >= best.t) {
        return best;
    }
    let p = o + t * d;
    let lo = frame.box_min;
    let hi = frame.box_max;
    // The other two coordinates must lie on the wall's rectangle.
    var inside = p.y >= lo.y && p.y <= hi.y;
    if (axis == 0u) {
        inside = inside && p.z >= lo.z && p.z <= hi.z;
    } else {
        inside = inside && p.x >= lo.x && p.x <= hi.x;
    }
    if (!inside) {
        return best;
    }
    return Hit(t, inward, MAT_WALL);
}

// Nearest opaque hit along the ray o + t d (d unit), t > 0. `walls`: false for rays from the
// sun: the case's walls receive shadows but cast none (the case is open to the sun, so a wall
// cut away for the eye can never darken the floor it shows).
fn trace_scene(frame: Frame, o: vec3<f32>, d: vec3<f32>, walls: bool) -> Hit {
    var best = Hit(NO_HIT, vec3<f32>(0.0, 1.0, 0.0), MAT_SKY);
    let lo = frame.box_min;
    let hi = frame.box_max;
    // Ground: the plane y = box_min.y seen from above.
    if (d.y < -1e-7 && (frame.walls & FACE_FLOOR) != 0u) {
        let t = (lo.y - o.y) / d.y;
        let p = o + t * d;
        let center = 0.5 * (lo.xz + hi.xz);
        if (t > 0.0 && length(p.xz - center) < GROUND_EXTENT) {
            best = Hit(t, vec3<f32>(0.0, 1.0, 0.0), MAT_GROUND);
        }
    }
    if (walls) {
        best = wall_hit(frame, o, d, 0u, lo.x, vec3<f32>(1.0, 0.0, 0.0), 0u, best);
        best = wall_hit(frame, o, d, 0u, hi.x, vec3<f32>(-1.0, 0.0, 0.0), 1u, best);
        best = wall_hit(frame, o, d, 2u, lo.z, vec3<f32>(0.0, 0.0, 1.0), 4u, best);
        best = wall_hit(frame, o, d, 2u, hi.z, vec3<f32>(0.0, 0.0, -1.0), 5u, best);
    }
    let count = min(SCENE_SPHERES, MAX_SPHERES);
    for (var i = 0u; i < count; i = i + 1u) {
        let s = frame.spheres[i];
        let oc = o - s.xyz;
        let b = dot(oc, d);
        let c = dot(oc, oc) - s.w * s.w;
        let disc = b * b - c;
        if (disc > 0.0) {
            let root = sqrt(disc);
            var t = -b - root;
            if (t <= 0.0) {
                t = -b + root; // origin inside the sphere: its far side
            }
            if (t > 0.0 && t < best.t) {
                let n = normalize(oc + t * d);
                best = Hit(t, select(n, -n, dot(n, d) > 0.0), MAT_SPHERE);
            }
        }
    }
    return best;
}

// Eye NDC depth (0..1) of a world point; 1 for the sky.
fn eye_depth(frame: Frame, world: vec3<f32>) -> f32 {
    let clip = frame.view_proj * vec4<f32>(world, 1.0);
    return clamp(clip.z / clip.w, 0.0, 1.0);
}

// The ray through NDC (x, y) of an inverse view-projection: origin on the near plane, unit dir.
fn ndc_ray(inv_view_proj: mat4x4<f32>, ndc: vec2<f32>) -> array<vec3<f32>, 2> {
    let near = inv_view_proj * vec4<f32>(ndc, 0.0, 1.0);
    let far = inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    let a = near.xyz / near.w;
    let b = far.xyz / far.w;
    return array<vec3<f32>, 2>(a, normalize(b - a));
}
