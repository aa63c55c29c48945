"""Per-frame quantities on the CPU: the half vector, the light's matrices, the uniform block.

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
        ("spheres", "<f4", (MAX_SPHERES, 4)),
    ]
)

#: Depth bias of shadow-map lookups, light NDC units (the map spans the box's depth).
SHADOW_BIAS = 0.004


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
    the box plus ``margin`` m (sprites reach out of the box by their radius)."""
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
        radius = params.sprite_size * smoothing_radius
        lvp, right, up = light_matrices(scene, radius)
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
        # Depth extent of the light frustum, m: turns a ramp of one sprite radius into NDC.
        depth_span = 2.0 * (glm.length(glm.vec3(*scene.box_max) - glm.vec3(*scene.box_min))
                            * 0.5 + radius)
        r["sprite"] = (radius, 1.0, params.fade_start, radius / depth_span)
        r["shafts"] = (
            params.shaft_density, params.shaft_weight, params.shaft_decay, params.shaft_exposure
        )
        r["spheres"] = 0.0
        for i, (c, rad) in enumerate(scene.spheres):
            r["spheres"][i] = (*c, rad)
        # counts.x and .w are left 0: the sphere count and the shaft samples are pipeline
        # constants of their passes (trace.wgsl, shafts.wgsl).
        r["counts"][1] = params.slices
        self.light_dir = glm.vec3(*scene.light_direction)

    def set_view(self, camera, size: tuple[int, int], light_size: int) -> None:
        """Per-frame parts: the camera's matrices, the half vector, the sun's screen position."""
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
        _put(r["camera_right"], right)
        _put(r["camera_up"], up)
        half, front_to_back = half_angle(forward, self.light_dir)
        self.half_vector, self.front_to_back = half, front_to_back
        _put(r["half_vector"], half, 1.0 if front_to_back else 0.0)
        r["viewport"] = (width, height, light_size, light_size)
        u, v, vis = sun_screen(vp, self.light_dir, forward)
        r["sun_screen"] = (u, v, vis, SHADOW_BIAS)

    def set_source(self, capacity: int, lifetime: float) -> None:
        """The particle pool's size and the particles' initial lifetime (s)."""
        self.record["counts"][2] = capacity
        self.record["sprite"][1] = lifetime

    def tobytes(self) -> bytes:
        return self.record.tobytes()


def world_to_pixel(camera, size, world) -> tuple[float, float, float]:
    """(x, y, depth) of a world point: framebuffer px (+Y down, 0 at the top-left corner) and
    eye NDC depth (0 near .. 1 far). For tests that look at the pixel where something is."""
    width, height = size
    clip = camera.view_projection(width / height) * glm.vec4(*world, 1.0)
    ndc = glm.vec3(clip) / clip.w
    return (ndc.x * 0.5 + 0.5) * width, (0.5 - ndc.y * 0.5) * height, ndc.z
