"""Pointer input as geometry, without a GPU: what a button press starts, the camera ray
through a pointer, picking and dragging a sphere, aiming the fan, and the orbit, pan and zoom
a drag or the wheel makes of the :class:`~pywgsmoke.render.camera.OrbitCamera`.

Pointer positions are logical pixels of a view ``size`` = (width, height), +y down, as
rendercanvas reports them; points and directions are world space (metres, +y up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

Vec3 = tuple[float, float, float]

#: The fan (middle button or alt-drag): the air's speed on its axis (m/s), its radius (m), and
#: how far it blows beyond the point the camera circles (m).
FAN_SPEED = 3.0
FAN_RADIUS = 0.25
FAN_REACH = 1.5
#: Fastest a dragged sphere moves through the smoke, m/s (a fast flick would fling it).
MAX_SPHERE_SPEED = 6.0
#: Degrees the camera turns per logical px of an orbit drag.
ORBIT_DEGREES_PER_PX = 0.3
#: A wheel delta of dy (px) multiplies the camera's distance by exp(ZOOM_PER_WHEEL * dy).
ZOOM_PER_WHEEL = 0.002

#: What a drag does (drag_mode).
MODES = ("fan", "sphere", "pan", "orbit")


def drag_mode(button: int, modifiers=()) -> str | None:
    """What pressing ``button`` (rendercanvas's: 1 left, 2 right, 3 middle) with
    ``modifiers`` held starts: one of MODES, or None for a button that does nothing."""
    if button == 3 or (button == 1 and "Alt" in modifiers):
        return "fan"
    if button == 1 and "Control" in modifiers:
        return "sphere"
    if button in (1, 2):
        return "pan" if button == 2 or "Shift" in modifiers else "orbit"
    return None


@dataclass
class Drag:
    """A button held: its mode (MODES) and where the pointer was last, logical px."""

    mode: str
    x: float
    y: float

    def move_to(self, x: float, y: float) -> tuple[float, float]:
        """The pointer is now at (x, y): the step from where it was, px."""
        dx, dy = x - self.x, y - self.y
        self.x, self.y = x, y
        return dx, dy


class Grab(NamedTuple):
    """A sphere held by the pointer: its index in the scene's spheres, and the depth of its
    centre along the camera's view axis (m), which fixes the plane it is dragged in."""

    index: int
    depth: float


class Fan(NamedTuple):
    """A fan's air: from ``position`` (world m) at ``velocity`` (m/s) within ``radius`` (m)
    of its axis, for ``length`` (m) along it (Simulation.set_fan's arguments)."""

    position: Vec3
    velocity: Vec3
    radius: float
    length: float


def _dot(a, b) -> float:
    return sum(x * y for x, y in zip(a, b))


def view_ray(camera, size, x: float, y: float) -> tuple[Vec3, Vec3]:
    """(camera position, unit direction) of the ray through pointer (x, y), world."""
    width, height = size
    direction = camera.ray(x, y, max(width, 1.0), max(height, 1.0))
    return tuple(camera.position), tuple(direction)


def pick_sphere(camera, size, x: float, y: float, spheres) -> Grab | None:
    """The nearest sphere of ``spheres`` (((x, y, z), radius) each, world m) the ray through
    (x, y) meets in front of the camera, or None."""
    origin, ray = view_ray(camera, size, x, y)
    best = None
    for i, (center, radius) in enumerate(spheres):
        to_center = [c - o for c, o in zip(center, origin)]
        along = _dot(to_center, ray)
        miss2 = _dot(to_center, to_center) - along * along
        if along > 0 and miss2 <= radius * radius and (best is None or along < best[1]):
            best = (i, along)
    if best is None:
        return None
    i, _ = best
    to_center = [c - o for c, o in zip(spheres[i][0], origin)]
    return Grab(i, _dot(to_center, camera.forward))


def drag_point(camera, size, x: float, y: float, depth: float) -> Vec3:
    """Where the ray through (x, y) meets the plane facing the camera at ``depth`` m along
    its view axis (a grabbed sphere's plane), world m."""
    origin, ray = view_ray(camera, size, x, y)
    along = depth / max(_dot(ray, camera.forward), 1e-6)
    return tuple(o + r * along for o, r in zip(origin, ray))


def inside_box(center: Vec3, radius: float, low: Vec3, high: Vec3) -> Vec3:
    """``center`` moved the least to keep a sphere of ``radius`` inside the box low..high
    (world m; the floor included), where the smoke is."""
    return tuple(min(max(c, lo + radius), hi - radius) for c, lo, hi in zip(center, low, high))


def sphere_step(here: Vec3, target: Vec3, seconds: float,
                max_speed: float = MAX_SPHERE_SPEED) -> tuple[Vec3, Vec3] | None:
    """(centre, velocity) of a sphere at ``here`` going to ``target`` (world m) in
    ``seconds`` of simulated time at most ``max_speed`` m/s: all the way when that is fast
    enough, else max_speed * seconds toward it. None when there is nothing to move."""
    step = [t - h for t, h in zip(target, here)]
    distance = math.sqrt(_dot(step, step))
    if distance == 0 or seconds <= 0:
        return None
    reach = min(distance, max_speed * seconds)
    center = tuple(h + s * reach / distance for h, s in zip(here, step))
    velocity = tuple(s * reach / distance / seconds for s in step)
    return center, velocity


def aim_fan(camera, size, x: float, y: float) -> Fan:
    """A fan at the camera blowing along the ray through (x, y), as far as the point the
    camera circles and FAN_REACH beyond."""
    origin, ray = view_ray(camera, size, x, y)
    velocity = tuple(FAN_SPEED * r for r in ray)
    return Fan(origin, velocity, FAN_RADIUS, camera.distance + FAN_REACH)


def orbit_drag(camera, dx: float, dy: float) -> None:
    """Turn ``camera`` by a drag of (dx, dy) px: right turns the view left around the
    target, down raises the camera."""
    camera.orbit(-ORBIT_DEGREES_PER_PX * dx, ORBIT_DEGREES_PER_PX * dy)


def pan_drag(camera, dx: float, dy: float, height: float) -> None:
    """Move ``camera``'s target with a drag of (dx, dy) px in a view ``height`` px high: the
    scene follows the pointer (a drag of the view's height moves it by the distance)."""
    height = max(height, 1.0)
    camera.pan(-dx / height, dy / height)


def wheel_zoom(camera, dy: float) -> None:
    """Zoom ``camera`` by a wheel delta of ``dy`` px (> 0 moves away)."""
    camera.zoom(math.exp(ZOOM_PER_WHEEL * dy))
