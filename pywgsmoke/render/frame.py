"""Per-frame quantities on the CPU: the half vector, the light's matrices, the frame block.

Spaces: world (m, +Y up); eye clip = ``camera.view_projection(aspect) * world``; light clip =
an orthographic view along the sun's rays (``-light_dir``) fitted around the box, NDC depth 0
nearest the sun; uv = texture coordinates 0..1 with +Y down.
"""

from __future__ import annotations

import math

import numpy as np
from pyglm import glm

from .scene import MAX_SPHERES

_V4 = ("<f4", (4,))
_M4 = ("<f4", (16,))  # column-major, as glm's to_bytes() writes it

FRAME_DTYPE = np.dtype(
    [
        ("view_proj", *_M4),
        ("inv_view_proj", *_M4),
        ("light_view_proj", *_M4),
        ("inv_light_view_proj", *_M4),
        ("camera_pos", *_V4),
        ("camera_right", *_V4),
        ("camera_up", *_V4),
        ("light_right", *_V4),
        ("light_up", *_V4),
        ("light_dir", *_V4),
        ("light_color", *_V4),
        ("half_vector", *_V4),
        ("sky_zenith", *_V4),
        ("sky_horizon", *_V4),
        ("ground_color", *_V4),
        ("wall_color", *_V4),
        ("sphere_color", *_V4),
        ("smoke_color", *_V4),
        ("color_attenuation", *_V4),
        ("box_min", *_V4),
        ("box_max", *_V4),
        ("sprite", *_V4),
        ("viewport", *_V4),
        ("shafts", *_V4),
        ("sun_screen", *_V4),
        ("counts", "<u4", (4,)),
        ("flags", "<u4", (4,)),
        ("camera_forward", *_V4),
        ("eye_viewport", *_V4),
        ("sprite_look", *_V4),
        ("sprite_motion", *_V4),
        ("phase", *_V4),
        ("extinction_tint", *_V4),
        ("volume_min", *_V4),
        ("volume_dims", *_V4),
        ("haze", *_V4),
        ("fades", *_V4),
        ("materials", "<f4", (4, 4)),
        ("fire", *_V4),
        ("spheres", "<f4", (MAX_SPHERES, 4)),
    ]
)

#: Depth bias of shadow-map lookups, light NDC units (the map spans the box's depth).
SHADOW_BIAS = 0.004

#: Frame.flags.x bits: the techniques switched on (RenderParams and Scene), read by the
#: shaders as uniform branches (loop counts are pipeline constants instead, see trace.wgsl).
FLAG_SMOOTH_FALLOFF = 1
FLAG_SMOKE_AMOUNT = 2
FLAG_SOFT_PARTICLES = 4
FLAG_UNIFIED_EXTINCTION = 8
FLAG_PER_PIXEL_LIGHT = 16
FLAG_AMBIENT_OCCLUSION = 32
FLAG_DEPTH_UPSAMPLE = 64
FLAG_GROUND_TILES = 128
FLAG_SHAFTS_MARCH = 256
FLAG_SHAFTS_RADIAL = 512
FLAG_MATERIALS = 1024

#: Each material's extinction over the smoke's (params.MATERIALS order): steam is thinner,
#: soot much thicker, fire (once cool) soot.
MATERIAL_EXTINCTION = (1.0, 0.75, 2.5, 2.5)

_PARAM_FLAGS = (
    ("smooth_falloff", FLAG_SMOOTH_FALLOFF), ("smoke_amount", FLAG_SMOKE_AMOUNT),
    ("soft_particles", FLAG_SOFT_PARTICLES), ("unified_extinction", FLAG_UNIFIED_EXTINCTION),
    ("per_pixel_light", FLAG_PER_PIXEL_LIGHT), ("ambient_occlusion", FLAG_AMBIENT_OCCLUSION),
    ("depth_upsample", FLAG_DEPTH_UPSAMPLE), ("materials", FLAG_MATERIALS),
)


def technique_flags(scene, params) -> int:
    """Frame.flags.x for a scene and its render parameters."""
    flags = 0
    for name, bit in _PARAM_FLAGS:
        if getattr(params, name):
            flags |= bit
    if scene.ground_tiles:
        flags |= FLAG_GROUND_TILES
    if params.shafts == "march":
        flags |= FLAG_SHAFTS_MARCH
    elif params.shafts == "radial":
        flags |= FLAG_SHAFTS_RADIAL
    return flags


def sprite_radius(params, smoothing_radius: float) -> tuple[float, float]:
    """(newborn, largest) sprite radius in m."""
    radius = params.sprite_size * smoothing_radius
    return radius, radius * params.sprite_growth_max


def volume_grid(scene, params, smoothing_radius: float) -> tuple[tuple, float, tuple]:
    """The smoke volume's cells: (origin m, cell size m, (nx, ny, nz)). It covers the box
    plus the largest sprite radius, ``params.volume_resolution`` cells along its longest
    side, cubic cells."""
    _, margin = sprite_radius(params, smoothing_radius)
    lo = [a - margin for a in scene.box_min]
    hi = [b + margin for b in scene.box_max]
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


def light_matrices(scene, margin: float) -> tuple[glm.mat4, glm.vec3, glm.vec3]:
    """(light_view_proj, light_right, light_up): an ortho view along the sun's rays fitted to
    the box plus ``margin`` m (sprites reach out of the box by their radius). Its depth range
    reaches on to where the box's shadow lands on the ground (at most four box diagonals
    away), so a low sun's shadows on the floor outside the box are not cut off."""
    lo, hi = glm.vec3(*scene.box_min), glm.vec3(*scene.box_max)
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


def _put(dst: np.ndarray, values, w: float = 0.0) -> None:
    v = list(values)
    dst[: len(v)] = v
    if len(v) < 4:
        dst[3] = w


def finite_vec(name: str, v) -> None:
    if not all(math.isfinite(float(x)) for x in v):
        raise ValueError(f"{name} has a non-finite component: {tuple(v)!r}")


class FrameState:
    """Builds the FRAME_DTYPE record for one frame; one instance reused (no per-frame arrays)."""

    def __init__(self) -> None:
        self.record = np.zeros((), FRAME_DTYPE)
        self.front_to_back = True
        self.half_vector = glm.vec3(0.0, 0.0, -1.0)

    def set_scene(self, scene, params, smoothing_radius: float) -> None:
        """Static parts: the scene's colours, box, spheres, the light's matrices."""
        r = self.record
        radius, largest = sprite_radius(params, smoothing_radius)
        lvp, right, up = light_matrices(scene, largest)
        self.light_view_proj = lvp
        r["light_view_proj"] = np.frombuffer(lvp.to_bytes(), np.float32)
        r["inv_light_view_proj"] = np.frombuffer(glm.inverse(lvp).to_bytes(), np.float32)
        _put(r["light_right"], right)
        _put(r["light_up"], up)
        cos_sun = math.cos(math.radians(scene.sun_angular_radius))
        _put(r["light_dir"], scene.light_direction, cos_sun)
        _put(r["light_color"], scene.light_color, scene.sun_intensity)
        _put(r["sky_zenith"], scene.sky_zenith, scene.sun_disc_intensity)
        _put(r["sky_horizon"], scene.sky_horizon, scene.ambient)
        _put(r["ground_color"], scene.ground_color)
        _put(r["wall_color"], scene.wall_color)
        _put(r["sphere_color"], scene.sphere_color)
        _put(r["smoke_color"], scene.smoke_color, params.sprite_alpha)
        _put(r["color_attenuation"], params.color_attenuation, params.shadow_alpha)
        _put(r["box_min"], scene.box_min)
        _put(r["box_max"], scene.box_max)
        # Light NDC depth per m along the sun's rays: turns a ramp of one sprite radius into NDC.
        centre = (glm.vec3(*scene.box_min) + glm.vec3(*scene.box_max)) * 0.5
        per_m = ((lvp * glm.vec4(centre - sun_vector(scene), 1.0)).z
                 - (lvp * glm.vec4(centre, 1.0)).z)
        r["sprite"] = (radius, 1.0, params.fade_start, radius * per_m)
        r["shafts"] = (
            params.shaft_density, params.shaft_weight, params.shaft_decay, params.shaft_exposure
        )
        r["spheres"] = 0.0
        for i, (c, rad) in enumerate(scene.spheres):
            r["spheres"][i] = (*c, rad)
        # counts.x and .w are left 0: the sphere count and the shaft samples are pipeline
        # constants of their passes (trace.wgsl, shafts.wgsl).
        r["counts"][1] = params.slices
        r["flags"] = (technique_flags(scene, params), 0, 0, 0)
        r["sprite_look"] = (params.sprite_growth, params.fade_in, params.noise_erosion,
                            params.noise_scale)
        r["sprite_motion"] = (params.noise_speed, params.shutter, params.extinction,
                              params.light_blur)
        r["phase"] = (params.phase_g, params.phase_back_g, params.phase_back, 0.0)
        # The part of a sprite's disc its falloff covers (integral over the unit disc / pi):
        # the splat of a particle into the smoke volume carries the same extinction.
        cover = 1.0 / 3.0 if params.smooth_falloff else 0.5
        _put(r["extinction_tint"], params.extinction_tint, cover)
        origin, cell, dims = volume_grid(scene, params, smoothing_radius)
        _put(r["volume_min"], origin, cell)
        r["volume_dims"] = (*dims, 0.0)
        r["haze"] = (params.haze, params.haze_g, 0.0, 0.0)
        r["fades"][:3] = (params.top_fade if scene.open_top else 0.0, scene.fog_start,
                          params.lone_fade)
        albedos = (scene.smoke_color, scene.steam_color, scene.soot_color, scene.soot_color)
        for i, (albedo, extinction) in enumerate(zip(albedos, MATERIAL_EXTINCTION)):
            r["materials"][i] = (*albedo, extinction)
        r["fire"] = (params.fire_temperature, params.fire_brightness, 0.6, 0.0)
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
        r["view_proj"] = np.frombuffer(vp.to_bytes(), np.float32)
        r["inv_view_proj"] = np.frombuffer(glm.inverse(vp).to_bytes(), np.float32)
        forward = camera.forward
        right, up = basis(forward)
        _put(r["camera_pos"], camera.position)
        _put(r["camera_forward"], forward, camera.near)
        r["eye_viewport"] = (*eye_size, camera.far, 0.0)
        _put(r["camera_right"], right)
        _put(r["camera_up"], up)
        half, front_to_back = half_angle(forward, self.light_dir)
        self.half_vector, self.front_to_back = half, front_to_back
        _put(r["half_vector"], half, 1.0 if front_to_back else 0.0)
        r["viewport"] = (width, height, light_size, light_size)
        u, v, vis = sun_screen(vp, self.light_dir, forward)
        r["sun_screen"] = (u, v, vis, SHADOW_BIAS)

    def set_source(self, capacity: int, lifetime: float, self_density: float = 0.0) -> None:
        """The particle pool's size, the particles' initial lifetime (s) and the density a
        particle alone has (its kernel's self term, kg/m^3; 0: unknown, no lone fade)."""
        self.record["counts"][2] = capacity
        self.record["sprite"][1] = lifetime
        self.record["fades"][3] = self_density

    def tobytes(self) -> bytes:
        return self.record.tobytes()


def world_to_pixel(camera, size, world) -> tuple[float, float, float]:
    """(x, y, depth) of a world point: framebuffer px (+Y down, 0 at the top-left corner) and
    eye NDC depth (0 near .. 1 far). For tests that look at the pixel where something is."""
    width, height = size
    clip = camera.view_projection(width / height) * glm.vec4(*world, 1.0)
    ndc = glm.vec3(clip) / clip.w
    return (ndc.x * 0.5 + 0.5) * width, (0.5 - ndc.y * 0.5) * height, ndc.z
