"""Per-frame quantities on the CPU: the half vector, the light's matrices, the frame block.

Spaces: world (m, +Y up); eye clip = ``camera.view_projection(aspect) * world``; light clip =
an orthographic view along the sun's rays (``-light_dir``) fitted around the box, NDC depth 0
nearest the sun; uv = texture coordinates 0..1 with +Y down.

:data:`FRAME` declares the frame block once: its numpy dtype (``FRAME.dtype``) is what
:class:`FrameState` fills, and :func:`wgsl_include` is the shaders' ``gen/frame.wgsl``.
"""

from __future__ import annotations

import math

import numpy as np
from pyglm import glm

from ..gpu.hoststruct import Const, HostStruct, wgsl_text
from ..sim.params import FACES, MAX_SPHERES

#: The ceiling's bit of World.wall_mask.
CEILING = 1 << FACES.index("ceiling")

#: Depth bias of shadow-map lookups, light NDC units (the map spans the box's depth).
SHADOW_BIAS = 0.004

#: A glowing fire particle's extinction over the smoke's (a cool one has its material's).
FIRE_EXTINCTION = 0.6

#: Each material's extinction over the smoke's (params.MATERIALS order): steam is thinner,
#: soot much thicker, fire (once cool) soot.
MATERIAL_EXTINCTION = (1.0, 0.75, 2.5, 2.5)

#: The particle whose opacity RenderParams.sprite_alpha (and extinction, shadow_alpha) is:
#: mass kg, rest density kg/m^3 and smoothing radius m of the default simulation's particle
#: (and the report's), at SimParams.resolution 1.
REFERENCE_PARTICLE = (5e-5, 0.59, 0.06)


def _column(mass: float, rest_density: float, smoothing_radius: float) -> float:
    # A particle's rest volume over the area ~ h^2 its sprite covers, m.
    return mass / rest_density / smoothing_radius**2


def particle_opacity(mass: float, rest_density: float, smoothing_radius: float) -> float:
    """A particle's share of the smoke's opacity, over REFERENCE_PARTICLE's: its rest volume
    m / rho0 over its sprite's area (sprite_size h, squared), (m / rho0) / h^2, over the same
    of the reference particle. Each particle's optical depth is scaled by it, so a region of
    smoke has the optical depth of its volume, whatever the particles it is made of: at
    SimParams.resolution r there are r^3 times the particles, each with a sprite of 1 / r^2
    the area and this factor 1 / r; a line of sight through a region meets r^3 / r^2 = r times
    the sprites, each 1 / r as opaque. 1.0 exactly for the reference particle."""
    return (_column(mass, rest_density, smoothing_radius) / _column(*REFERENCE_PARTICLE))


#: The techniques a frame may switch on (RenderParams and Scene): bit i of Frame.flags is
#: technique i, ``FLAG_<NAME>`` in WGSL. The shaders read them as uniform branches (loop counts
#: are pipeline constants instead, see trace.wgsl).
TECHNIQUES = (
    "smooth_falloff", "smoke_amount", "soft_particles", "unified_extinction",
    "per_pixel_light", "ambient_occlusion", "depth_upsample", "ground_tiles", "shafts_march",
    "shafts_radial", "materials", "ground_fade", "scene_antialias", "sky_from_above",
    "fine_edge",
)
FLAGS = {name: 1 << i for i, name in enumerate(TECHNIQUES)}

#: Techniques that are a RenderParams switch of the same name.
_PARAM_SWITCHES = ("smooth_falloff", "smoke_amount", "soft_particles", "unified_extinction",
                   "per_pixel_light", "ambient_occlusion", "depth_upsample", "materials",
                   "scene_antialias", "sky_from_above")

#: Most point lights the fire's glow is reduced to (RenderParams.fire_light).
MAX_FIRE_LIGHTS = 4

FIRE_LIGHT = HostStruct("FireLight", [
    ("position", "vec3<f32>", "the glow's centre, weighted by its light, world m"),
    ("spread", "f32", "the glow's rms distance from it, m"),
    ("intensity", "vec3<f32>", "rgb radiant intensity: the irradiance at 1 m, HDR"),
    ("power", "f32", "its luminance (0: no light)"),
], doc="One light of the fire's glow, reduced on the GPU (wgsl/render/fire_light.wgsl).")

FIRE_SUM = HostStruct("FireSum", [
    ("moment", "vec4<f32>", "xyz sum of w (x - anchor) m, w sum of w |x - anchor|^2"),
    ("light", "vec4<f32>", "rgb sum of intensities, w sum of the weights w"),
    ("area", "vec4<f32>", "x sum of the particles' opaque areas, m^2"),
], doc="A workgroup's sums toward one FireLight (w: a particle's luminance times its area).")

FRAME = HostStruct("Frame", [
    ("view_proj", "mat4x4<f32>", "world -> eye clip"),
    ("inv_view_proj", "mat4x4<f32>", "eye clip -> world"),
    ("light_view_proj", "mat4x4<f32>", "world -> light clip"),
    ("inv_light_view_proj", "mat4x4<f32>", "light clip -> world"),
    # The eye.
    ("camera_pos", "vec3<f32>", "world m"),
    ("near", "f32", "near plane, m along camera_forward"),
    ("camera_forward", "vec3<f32>", "unit view direction, world"),
    ("far", "f32", "far plane, m along camera_forward"),
    ("camera_right", "vec3<f32>", "unit, world: eye sprites' x axis"),
    ("eye_height", "f32", "eye buffer height, px"),
    ("camera_up", "vec3<f32>", "unit, world: eye sprites' y axis"),
    ("light_buffer_size", "f32", "light buffer side, px"),
    # The sun.
    ("light_right", "vec3<f32>", "unit, world: light sprites' x axis"),
    ("cos_sun_radius", "f32", "cosine of the sun's angular radius"),
    ("light_up", "vec3<f32>", "unit, world: light sprites' y axis"),
    ("sun_intensity", "f32", "the sun's HDR scale"),
    ("light_dir", "vec3<f32>", "unit, world, TOWARD the sun"),
    ("sun_disc_radiance", "f32", "the sun disc's HDR radiance, times light_color"),
    ("light_color", "vec3<f32>", "rgb 0..1"),
    ("ambient", "f32", "sky light on surfaces and smoke, part of the sky colour"),
    ("half_vector", "vec3<f32>", "unit slice axis, world: slices drawn by ascending dot"),
    ("flags", "u32", "technique bits (FLAG_*)"),
    ("sun_uv", "vec2<f32>", "the sun's screen position, uv (+Y down)"),
    ("shaft_visibility", "f32", "0..1: 0 with the sun behind the viewer"),
    ("shaft_density", "f32", "the radial blur's reach toward the sun, part of the way"),
    ("shaft_weight", "f32", "each blur sample's weight"),
    ("shaft_decay", "f32", "each further sample's weight over the one before"),
    ("shaft_exposure", "f32", "the shafts' brightness"),
    ("slices", "u32", "half-angle slices"),
    # The scene's colours and box.
    ("sky_zenith", "vec3<f32>", "rgb radiance"),
    ("capacity", "u32", "particle pool slots"),
    ("sky_horizon", "vec3<f32>", "rgb radiance"),
    ("fog_start", "f32", "distance where the ground's aerial fog starts, m"),
    ("ground_color", "vec3<f32>", "rgb albedo"),
    ("top_fade", "f32", "band below release_top where sprites fade, m (0: none)"),
    ("wall_color", "vec3<f32>", "rgb albedo"),
    ("sphere_color", "vec3<f32>", "rgb albedo"),
    ("box_min", "vec3<f32>", "world m"),
    ("walls", "u32", "the box's faces that are walls, a bit each (sim params.FACES)"),
    ("box_max", "vec3<f32>", "world m"),
    ("release_top", "f32", "world y where the simulation releases rising smoke, m"),
    # The smoke's sprites.
    ("smoke_color", "vec3<f32>", "rgb albedo"),
    ("sprite_alpha", "f32", "opacity of a newborn sprite's centre"),
    ("color_attenuation", "vec3<f32>", "rgb absorbed from the light per sprite"),
    ("shadow_alpha", "f32", "scale of color_attenuation"),
    ("extinction_tint", "vec3<f32>", "per-channel factor of the light's extinction"),
    ("falloff_cover", "f32", "the part of the unit disc the sprite's falloff covers"),
    ("sprite_radius", "f32", "a newborn sprite's radius, m"),
    ("lifetime", "f32", "a newborn particle's lifetime left, s"),
    ("fade_start", "f32", "age fraction where the opacity starts its fade, 0..1"),
    ("smoke_depth_ramp", "f32", "one sprite radius along the sun's rays, light NDC depth"),
    ("sprite_growth", "f32", "radius 1 + sprite_growth times the newborn one at the end of life"),
    ("fade_in", "f32", "s over which a newborn sprite fades in (0: none)"),
    ("noise_erosion", "f32", "0..1 of a sprite the detail noise may cut away"),
    ("noise_scale", "f32", "noise periods across a sprite's radius"),
    ("noise_speed", "f32", "noise drift, periods/s"),
    ("edge_detail", "f32", "0..1 of a sprite's edge the world-space detail may cut (0: off)"),
    ("detail_tiles", "f32", "the detail's first octave, noise tiles per m"),
    ("detail_phase", "f32", "0..1 through the detail's flow cycle"),
    ("detail_period", "f32", "the detail's flow cycle, s"),
    ("edge_sharpness", "f32", "a sprite's density is scaled by this, then clamped to 1"),
    ("self_shadow", "f32", "a particle's shadow on itself, times its optical depth (0: off)"),
    ("scattering_weight", "f32", "each multiple-scattering octave's weight over the one before"),
    ("powder", "f32", "0..1 of the beer-powder darkening away from the sun (0: off)"),
    ("shutter", "f32", "motion blur exposure, s"),
    ("extinction", "f32", "optical depth of a newborn sprite's centre"),
    ("light_blur", "f32", "light buffer blur radius, texels"),
    ("phase_g", "f32", "the smoke's forward lobe asymmetry"),
    ("phase_back_g", "f32", "its back lobe's asymmetry"),
    ("phase_back", "f32", "its back lobe's weight 0..1"),
    ("lone_fade", "f32", "drawn whole from 1 + lone_fade times lone_density"),
    ("lone_density", "f32", "a lone particle's density, kg/m^3 (0: unknown)"),
    ("particle_opacity", "f32", "a particle's opacity over REFERENCE_PARTICLE's (1: unknown)"),
    ("fire_temperature", "f32", "K above ambient of a fully glowing fire particle"),
    ("fire_brightness", "f32", "the glow's HDR radiance there, over sun_intensity"),
    # The air and the smoke volume.
    ("haze", "f32", "air scattering at the box's centre, 1/m"),
    ("haze_g", "f32", "its phase asymmetry"),
    ("volume_min", "vec3<f32>", "smoke volume origin, world m"),
    ("volume_cell", "f32", "smoke volume cell side, m"),
    ("volume_dims", "vec3<f32>", "smoke volume cells along x, y, z"),
    # Per particle material (params.MATERIALS: smoke, steam, soot, fire).
    ("materials", "array<vec4<f32>, 4>", "rgb albedo, w extinction over the smoke's"),
    ("spheres", f"array<vec4<f32>, {MAX_SPHERES}>", "xyz centre world m, w radius m"),
    # The fire's light: anchors from the CPU, the lights reduced and copied in on the GPU.
    ("fire_light", "f32", "the fire's light over its glow's radiant intensity (0: off)"),
    ("fire_count", "u32", "fire anchors (and lights) in use, 0..MAX_FIRE_LIGHTS"),
    ("fire_anchors", f"array<vec4<f32>, {MAX_FIRE_LIGHTS}>", "xyz a fire's place, world m"),
    ("fire_lights", f"array<FireLight, {MAX_FIRE_LIGHTS}>", "written on the GPU each frame"),
], doc="The renderer's per-frame block (pywgsmoke.render.frame.FRAME).", nested=(FIRE_LIGHT,))

#: Frame fields the GPU writes (copied in before the passes that read them), not FrameState.
GPU_WRITTEN = ("fire_lights",)

def wgsl_include() -> str:
    """``gen/frame.wgsl``: the Frame struct and the constants the shaders share with Python."""
    return wgsl_text(
        Const("MAX_SPHERES", MAX_SPHERES, doc="Most spheres a scene has "
              "(pywgsmoke.sim.params.MAX_SPHERES)."),
        Const("FACE_FLOOR", 1 << FACES.index("floor"), doc="The floor's bit of Frame.walls: the "
              "ground is drawn where the floor is a wall."),
        Const("SHADOW_BIAS", SHADOW_BIAS, "f32", "Depth bias of shadow-map lookups, light NDC."),
        Const("FIRE_EXTINCTION", FIRE_EXTINCTION, "f32",
              "A glowing fire particle's extinction over the smoke's."),
        Const("MAX_FIRE_LIGHTS", MAX_FIRE_LIGHTS, doc="Most lights of the fire's glow "
              "(pywgsmoke.render.frame.MAX_FIRE_LIGHTS)."),
        *(Const(f"FLAG_{name.upper()}", bit,
                doc="Frame.flags bits (pywgsmoke.render.frame.TECHNIQUES)." if bit == 1 else "")
          for name, bit in FLAGS.items()),
        FIRE_LIGHT, FIRE_SUM, FRAME,
    )


def fine_edge_on(params) -> bool:
    """Whether the composite puts back the detail finer than the eye buffer
    (RenderParams.fine_edge): there is none at eye_scale 1, or without the detail."""
    return params.fine_edge and params.eye_scale < 1.0 and params.edge_detail > 0.0


def technique_flags(scene, params) -> int:
    """Frame.flags for a scene and its render parameters."""
    flags = 0
    for name in _PARAM_SWITCHES:
        if getattr(params, name):
            flags |= FLAGS[name]
    if scene.ground_tiles:
        flags |= FLAGS["ground_tiles"]
    if scene.ground_fade:
        flags |= FLAGS["ground_fade"]
    if fine_edge_on(params):
        flags |= FLAGS["fine_edge"]
    if params.shafts == "march":
        flags |= FLAGS["shafts_march"]
    elif params.shafts == "radial":
        flags |= FLAGS["shafts_radial"]
    return flags


def sprite_radius(params, smoothing_radius: float) -> tuple[float, float]:
    """(newborn, largest) sprite radius in m."""
    radius = params.sprite_size * smoothing_radius
    return radius, radius * params.sprite_growth_max


def volume_grid(world, params, smoothing_radius: float) -> tuple[tuple, float, tuple]:
    """The smoke volume's cells: (origin m, cell size m, (nx, ny, nz)). It covers the
    world's box plus the largest sprite radius, ``params.volume_resolution`` cells along its
    longest side, cubic cells."""
    _, margin = sprite_radius(params, smoothing_radius)
    lo = [a - margin for a in world.box_min]
    hi = [b + margin for b in world.box_max]
    cell = max(b - a for a, b in zip(lo, hi)) / params.volume_resolution
    dims = tuple(max(2, math.ceil((b - a) / cell - 1e-6)) for a, b in zip(lo, hi))
    return tuple(lo), cell, dims


def half_angle(view_dir, light_dir) -> tuple[glm.vec3, bool]:
    """The slice axis and the eye's drawing order.

    ``view_dir``: the camera's forward direction; ``light_dir``: TOWARD the sun (world, unit).
    The sun's rays travel along ``-light_dir``. Slices must be drawn in the order the light
    meets them (front to back from the sun), so the axis ``s`` returned always has
    ``dot(s, -light_dir) > 0`` and particles are drawn by ascending ``dot(position, s)``:

    - viewer looks the way the light travels (``dot(view, light) <= 0``): ``s = normalize(view -
      light)``, which also points away from the eye: the eye pass goes front to back (True);
    - viewer faces the sun (``dot(view, light) > 0``): ``s = normalize(-view - light)``, toward
      the eye: back to front (False).

    ``s`` never degenerates: the sum has length >= sqrt(2) in either branch, also with the light
    exactly along (or against) the view.
    """
    view = glm.normalize(glm.vec3(*view_dir))
    light = glm.normalize(glm.vec3(*light_dir))
    if glm.dot(view, light) <= 0.0:
        return glm.normalize(view - light), True
    return glm.normalize(-view - light), False


def basis(forward: glm.vec3) -> tuple[glm.vec3, glm.vec3]:
    """(right, up) unit vectors perpendicular to ``forward``, as glm.lookAt builds them."""
    hint = glm.vec3(0.0, 1.0, 0.0) if abs(forward.y) < 0.999 else glm.vec3(0.0, 0.0, 1.0)
    right = glm.normalize(glm.cross(forward, hint))
    return right, glm.cross(right, forward)


def light_matrices(scene, world, margin: float) -> tuple[glm.mat4, glm.vec3, glm.vec3]:
    """(light_view_proj, light_right, light_up): an ortho view along the scene's sun rays
    fitted to the world's box plus ``margin`` m (sprites reach out of the box by their
    radius). Its depth range reaches on to where the box's shadow lands on the ground (at most
    four box diagonals away), so a low sun's shadows on the floor outside the box are not cut
    off."""
    lo, hi = glm.vec3(*world.box_min), glm.vec3(*world.box_max)
    center = (lo + hi) * 0.5
    radius = glm.length(hi - lo) * 0.5 + margin
    light = glm.vec3(*scene.light_direction)
    forward = -light
    right, up = basis(forward)
    eye = center + light * (radius * 2.0)
    view = glm.lookAtRH(eye, center, up)
    corners = [glm.vec3(x, y, z) for x in (lo.x, hi.x) for y in (lo.y, hi.y) for z in (lo.z, hi.z)]
    pts = [view * glm.vec4(c, 1.0) for c in corners]
    xs, ys, zs = [p.x for p in pts], [p.y for p in pts], [p.z for p in pts]
    if light.y > 1e-6:
        # The sun's ray through each upper corner (and the margin above it) meets the ground
        # this far beyond the corner: only the depth grows, x and y stay the corner's.
        reach = min((hi.y - lo.y + margin) / light.y, 8.0 * radius)
        zs.append(min(zs) - reach)
    proj = glm.orthoRH_ZO(
        min(xs) - margin, max(xs) + margin, min(ys) - margin, max(ys) + margin,
        -max(zs) - margin, -min(zs) + margin,
    )
    return proj * view, right, up


def sun_screen(view_proj: glm.mat4, light_dir, view_dir) -> tuple[float, float, float]:
    """(u, v, visibility) of the sun on screen: uv +Y down; visibility 0 when the sun is behind
    the viewer, rising to 1 as it comes within about 75 degrees of the view direction."""
    light = glm.vec3(*light_dir)
    clip = view_proj * glm.vec4(light, 0.0)  # a direction: the point at infinity
    facing = glm.dot(glm.normalize(glm.vec3(*view_dir)), light)
    if clip.w <= 1e-6 or facing <= 0.0:
        return 0.5, 0.5, 0.0
    u = clip.x / clip.w * 0.5 + 0.5
    v = 0.5 - clip.y / clip.w * 0.5
    return u, v, min(1.0, facing * 4.0)


def sun_vector(scene) -> glm.vec3:
    """The scene's unit vector toward the sun."""
    return glm.normalize(glm.vec3(*scene.light_direction))


def finite_vec(name: str, v) -> None:
    if not all(math.isfinite(float(x)) for x in v):
        raise ValueError(f"{name} has a non-finite component: {tuple(v)!r}")


class FrameState:
    """Fills the frame block (``FRAME.dtype``) for one frame; one instance reused (no
    per-frame arrays)."""

    def __init__(self) -> None:
        self.record = np.zeros((), FRAME.dtype)
        self.front_to_back = True
        self.half_vector = glm.vec3(0.0, 0.0, -1.0)

    def set_scene(self, scene, world, params, smoothing_radius: float) -> None:
        """Static parts: the scene's light and colours, the world's box and spheres, the
        light's matrices."""
        r = self.record
        radius, largest = sprite_radius(params, smoothing_radius)
        lvp, right, up = light_matrices(scene, world, largest)
        self.light_view_proj = lvp
        r["light_view_proj"] = np.frombuffer(lvp.to_bytes(), np.float32).reshape(4, 4)
        r["inv_light_view_proj"] = np.frombuffer(glm.inverse(lvp).to_bytes(),
                                                 np.float32).reshape(4, 4)
        r["light_right"] = right
        r["light_up"] = up
        r["light_dir"] = scene.light_direction
        r["cos_sun_radius"] = math.cos(math.radians(scene.sun_angular_radius))
        r["light_color"] = scene.light_color
        r["sun_intensity"] = scene.sun_intensity
        r["sky_zenith"] = scene.sky_zenith
        r["sun_disc_radiance"] = scene.sun_disc_intensity
        r["sky_horizon"] = scene.sky_horizon
        r["ambient"] = scene.ambient
        r["ground_color"] = scene.ground_color
        r["wall_color"] = scene.wall_color
        r["sphere_color"] = scene.sphere_color
        r["smoke_color"] = scene.smoke_color
        r["sprite_alpha"] = params.sprite_alpha
        r["color_attenuation"] = params.color_attenuation
        r["shadow_alpha"] = params.shadow_alpha
        r["box_min"] = world.box_min
        r["box_max"] = world.box_max
        r["walls"] = world.wall_mask
        r["release_top"] = world.release_max[1]
        # Light NDC depth per m along the sun's rays: turns a ramp of one sprite radius into NDC.
        centre = (glm.vec3(*world.box_min) + glm.vec3(*world.box_max)) * 0.5
        per_m = ((lvp * glm.vec4(centre - sun_vector(scene), 1.0)).z
                 - (lvp * glm.vec4(centre, 1.0)).z)
        r["sprite_radius"] = radius
        r["fade_start"] = params.fade_start
        r["smoke_depth_ramp"] = radius * per_m
        r["shaft_density"] = params.shaft_density
        r["shaft_weight"] = params.shaft_weight
        r["shaft_decay"] = params.shaft_decay
        r["shaft_exposure"] = params.shaft_exposure
        r["spheres"] = 0.0
        for i, (c, rad) in enumerate(world.spheres):
            r["spheres"][i] = (*c, rad)
        # The sphere count and the shaft samples are pipeline constants of their passes
        # (trace.wgsl, shafts.wgsl), not part of the block.
        r["slices"] = params.slices
        r["flags"] = technique_flags(scene, params)
        r["sprite_growth"] = params.sprite_growth
        r["fade_in"] = params.fade_in
        r["noise_erosion"] = params.noise_erosion
        r["noise_scale"] = params.noise_scale
        r["noise_speed"] = params.noise_speed
        r["edge_detail"] = params.edge_detail
        r["detail_tiles"] = 1.0 / (params.detail_size * smoothing_radius)
        r["detail_period"] = params.detail_period
        r["edge_sharpness"] = params.edge_sharpness
        r["self_shadow"] = params.self_shadow
        r["powder"] = params.powder
        r["scattering_weight"] = params.scattering_weight
        r["shutter"] = params.shutter
        r["extinction"] = params.extinction
        r["light_blur"] = params.light_blur
        r["phase_g"] = params.phase_g
        r["phase_back_g"] = params.phase_back_g
        r["phase_back"] = params.phase_back
        # The part of a sprite's disc its falloff covers (integral over the unit disc / pi):
        # the splat of a particle into the smoke volume carries the same extinction.
        r["extinction_tint"] = params.extinction_tint
        r["falloff_cover"] = 1.0 / 3.0 if params.smooth_falloff else 0.5
        origin, cell, dims = volume_grid(world, params, smoothing_radius)
        r["volume_min"] = origin
        r["volume_cell"] = cell
        r["volume_dims"] = dims
        r["haze"] = params.haze
        r["haze_g"] = params.haze_g
        # Smoke rising through an open top is released at release_top: it fades out before.
        r["top_fade"] = params.top_fade if not world.wall_mask & CEILING else 0.0
        r["fog_start"] = scene.fog_start
        r["lone_fade"] = params.lone_fade
        albedos = (scene.smoke_color, scene.steam_color, scene.soot_color, scene.soot_color)
        for i, (albedo, extinction) in enumerate(zip(albedos, MATERIAL_EXTINCTION)):
            r["materials"][i] = (*albedo, extinction)
        r["fire_temperature"] = params.fire_temperature
        r["fire_brightness"] = params.fire_brightness
        self.light_dir = glm.vec3(*scene.light_direction)

    def set_view(self, camera, size: tuple[int, int], light_size: int,
                 eye_size: tuple[int, int] | None = None) -> None:
        """Per-frame parts: the camera's matrices, the half vector, the sun's screen position.
        ``size``: the output px; ``eye_size``: the eye buffer's px (default ``size``)."""
        eye_size = eye_size or size
        camera.validate()
        width, height = size
        r = self.record
        vp = camera.view_projection(width / height)
        finite_vec("camera view-projection", vp.to_list()[0] + vp.to_list()[3])
        r["view_proj"] = np.frombuffer(vp.to_bytes(), np.float32).reshape(4, 4)
        r["inv_view_proj"] = np.frombuffer(glm.inverse(vp).to_bytes(), np.float32).reshape(4, 4)
        forward = camera.forward
        right, up = basis(forward)
        r["camera_pos"] = camera.position
        r["camera_forward"] = forward
        r["near"] = camera.near
        r["far"] = camera.far
        r["eye_height"] = eye_size[1]
        r["light_buffer_size"] = light_size
        r["camera_right"] = right
        r["camera_up"] = up
        half, front_to_back = half_angle(forward, self.light_dir)
        self.half_vector, self.front_to_back = half, front_to_back
        r["half_vector"] = half
        u, v, vis = sun_screen(vp, self.light_dir, forward)
        r["sun_uv"] = (u, v)
        r["shaft_visibility"] = vis

    def set_fires(self, anchors, scale: float) -> None:
        """The fire anchors (world m, at most MAX_FIRE_LIGHTS: each glowing particle joins the
        light of the nearest) and RenderParams.fire_light; no anchors, no fire light."""
        anchors = list(anchors)[:MAX_FIRE_LIGHTS]
        r = self.record
        r["fire_light"] = scale
        r["fire_count"] = len(anchors) if scale > 0 else 0
        r["fire_anchors"] = 0.0
        for i, a in enumerate(anchors):
            r["fire_anchors"][i] = (*a, 1.0)

    def set_source(self, capacity: int, lifetime: float, self_density: float = 0.0,
                   opacity: float = 1.0, time: float = 0.0) -> None:
        """The particle pool's size, the particles' initial lifetime (s), the density a
        particle alone has (its kernel's self term, kg/m^3; 0: unknown, no lone fade), a
        particle's opacity over the reference particle's (:func:`particle_opacity`) and the
        source's simulated time (s), which the detail's flow cycle follows (its phase is taken
        in float64 here, so it keeps its precision over any run)."""
        period = float(self.record["detail_period"])
        self.record["detail_phase"] = math.fmod(time / period, 1.0) % 1.0 if period > 0 else 0.0
        self.record["capacity"] = capacity
        self.record["lifetime"] = lifetime
        self.record["lone_density"] = self_density
        self.record["particle_opacity"] = opacity

    def tobytes(self) -> bytes:
        return self.record.tobytes()


def world_to_pixel(camera, size, world) -> tuple[float, float, float]:
    """(x, y, depth) of a world point: framebuffer px (+Y down, 0 at the top-left corner) and
    eye NDC depth (0 near .. 1 far). For tests that look at the pixel where something is."""
    width, height = size
    clip = camera.view_projection(width / height) * glm.vec4(*world, 1.0)
    ndc = glm.vec3(clip) / clip.w
    return (ndc.x * 0.5 + 0.5) * width, (0.5 - ndc.y * 0.5) * height, ndc.z
