"""The Scene: what surrounds the smoke (box, spheres) and how it is lit (sun, sky).

World space: metres, +Y up. The box is the simulation's domain: its floor is drawn as part of
an unbounded ground plane (ending 40 m out), its four walls as a cut-away display case (a wall
is drawn only where its inside faces the viewer), and it has no lid. The walls receive shadows
but cast none: the case is open to the sun. Colours are linear RGB; ``light_color`` is the
sun's colour, each channel 0..1 (the light buffer stores 1 - transmitted light, so it must not
exceed 1); ``sun_intensity`` scales it to HDR radiance.

The default shot is lit from behind and to the side, low (a three-quarter back light): the
smoke's lit rim and forward-scattering glow face the camera together with its self-shadowed
body, and the case's far walls, dark and unlit from inside, are the backdrop the white smoke
stands against. :meth:`Scene.seed` is the seed's scene (the sun beside the viewer, light walls,
a tiled floor), for comparisons.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..sim.params import MAX_SPHERES, SimParams

Vec3 = tuple[float, float, float]


def _vec3(name: str, value, *, low: float | None = None, high: float | None = None) -> Vec3:
    try:
        v = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise ValueError(f"scene.{name} must be 3 numbers, got {value!r}") from None
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        raise ValueError(f"scene.{name} must be 3 finite numbers, got {value!r}")
    for x in v:
        if (low is not None and x < low) or (high is not None and x > high):
            raise ValueError(f"scene.{name}={value!r}: each component must lie in {low}..{high}")
    return v  # type: ignore[return-value]


def _scalar(name: str, value, low: float, high: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"scene.{name} must be a number, got {value!r}") from None
    if not (math.isfinite(x) and low <= x <= high):
        raise ValueError(f"scene.{name}={value!r} outside {low}..{high}")
    return x


def _switch(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"scene.{name}={value!r} must be true or false")
    return value


@dataclass
class Scene:
    """Box, spheres, sun and sky. ``light_direction`` points TOWARD the sun (world, any length)."""

    # The simulation's default box and spheres.
    box_min: Vec3 = field(default_factory=lambda: SimParams().domain_min)
    box_max: Vec3 = field(default_factory=lambda: SimParams().domain_max)
    spheres: tuple[tuple[Vec3, float], ...] = field(default_factory=lambda: SimParams().spheres)
    light_direction: Vec3 = (-0.908, 0.342, -0.243)
    light_color: Vec3 = (1.0, 0.93, 0.8)
    sun_intensity: float = 1.8
    sun_angular_radius: float = 2.0  # degrees (the real sun: 0.27; larger reads better)
    sun_disc_intensity: float = 40.0  # HDR radiance of the disc, times light_color
    sky_zenith: Vec3 = (0.12, 0.26, 0.62)
    sky_horizon: Vec3 = (0.55, 0.62, 0.74)
    ambient: float = 0.35  # sky light on surfaces and smoke, fraction of the sky colour
    fog_start: float = 10.0  # m from the camera where the ground starts fading into the horizon
    ground_color: Vec3 = (0.42, 0.40, 0.37)
    wall_color: Vec3 = (0.13, 0.14, 0.16)
    sphere_color: Vec3 = (0.75, 0.30, 0.22)
    smoke_color: Vec3 = (0.85, 0.85, 0.88)
    steam_color: Vec3 = (0.95, 0.96, 0.98)  # the steam material's albedo: white vapour
    soot_color: Vec3 = (0.07, 0.065, 0.06)  # soot's (and cooled fire's): dark, absorbing
    ground_tiles: bool = False  # 10 cm tiles on the box's floor: shadows are easy to measure
    # The box has no lid (SimParams.open_top): the simulation removes smoke rising through
    # the top, so the sprites fade out below it (RenderParams.top_fade) instead of vanishing.
    open_top: bool = field(default_factory=lambda: SimParams().open_top)

    @classmethod
    def default(cls) -> Scene:
        """The simulation's default box and spheres with a low sun behind and beside the
        default camera."""
        return cls()

    @classmethod
    def seed(cls, **changes) -> Scene:
        """The seed's scene: its box and spheres (SimParams.seed_model()), the sun about 38
        degrees off its camera's back axis, light grey walls, a tiled floor."""
        model = SimParams.seed_model()
        seed = dict(box_min=model.domain_min, box_max=model.domain_max, spheres=model.spheres,
                    open_top=model.open_top, fog_start=4.0, light_direction=(0.8, 0.36, 0.3),
                    wall_color=(0.50, 0.52, 0.56), ground_tiles=True)
        return cls(**{**seed, **changes})

    @classmethod
    def from_sim_params(cls, params, **overrides) -> Scene:
        """The box and spheres of a SimParams (``domain_min``, ``domain_max``, ``spheres``,
        ``open_top`` when it has one)."""
        spheres = tuple((tuple(c), float(r)) for c, r in params.spheres)
        return cls(
            box_min=tuple(params.domain_min),
            box_max=tuple(params.domain_max),
            spheres=spheres,
            open_top=bool(getattr(params, "open_top", False)),
            **overrides,
        )

    def with_(self, **changes) -> Scene:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def validated(self) -> Scene:
        """A normalised copy (unit light direction, tuples of floats); ValueError if unusable."""
        box_min = _vec3("box_min", self.box_min)
        box_max = _vec3("box_max", self.box_max)
        if not all(a < b for a, b in zip(box_min, box_max)):
            raise ValueError(
                f"scene.box_min={box_min} must be below box_max={box_max} on every axis"
            )
        if len(self.spheres) > MAX_SPHERES:
            raise ValueError(f"scene.spheres: {len(self.spheres)} spheres, at most {MAX_SPHERES}")
        spheres = []
        for i, sphere in enumerate(self.spheres):
            try:
                center, radius = sphere
            except (TypeError, ValueError):
                raise ValueError(
                    f"scene.spheres[{i}] must be ((x, y, z), r), got {sphere!r}"
                ) from None
            c = _vec3(f"spheres[{i}].center", center)
            r = _scalar(f"spheres[{i}].radius", radius, 1e-6, 1e6)
            spheres.append((c, r))
        light = _vec3("light_direction", self.light_direction)
        norm = math.sqrt(sum(x * x for x in light))
        if not norm > 1e-12:
            raise ValueError(f"scene.light_direction={self.light_direction!r} has no direction")
        if abs(norm - 1.0) > 1e-12:  # a unit vector stays as it is: a dump reads back equal
            light = tuple(x / norm for x in light)
        return replace(
            self,
            box_min=box_min,
            box_max=box_max,
            spheres=tuple(spheres),
            light_direction=light,
            light_color=_vec3("light_color", self.light_color, low=0.0, high=1.0),
            sun_intensity=_scalar("sun_intensity", self.sun_intensity, 0.0, 1e4),
            sun_angular_radius=_scalar("sun_angular_radius", self.sun_angular_radius, 0.01, 20.0),
            sun_disc_intensity=_scalar("sun_disc_intensity", self.sun_disc_intensity, 0.0, 1e6),
            sky_zenith=_vec3("sky_zenith", self.sky_zenith, low=0.0, high=1e4),
            sky_horizon=_vec3("sky_horizon", self.sky_horizon, low=0.0, high=1e4),
            ambient=_scalar("ambient", self.ambient, 0.0, 100.0),
            fog_start=_scalar("fog_start", self.fog_start, 0.0, 1e4),
            ground_color=_vec3("ground_color", self.ground_color, low=0.0, high=1.0),
            wall_color=_vec3("wall_color", self.wall_color, low=0.0, high=1.0),
            sphere_color=_vec3("sphere_color", self.sphere_color, low=0.0, high=1.0),
            smoke_color=_vec3("smoke_color", self.smoke_color, low=0.0, high=1.0),
            steam_color=_vec3("steam_color", self.steam_color, low=0.0, high=1.0),
            soot_color=_vec3("soot_color", self.soot_color, low=0.0, high=1.0),
            ground_tiles=_switch("ground_tiles", self.ground_tiles),
            open_top=_switch("open_top", self.open_top),
        )
