"""The Scene: how what surrounds the smoke looks and is lit (sun, sky, colours).

What it is made of, the box and the spheres, is the simulation's (:class:`pywgsmoke.sim.World`,
a particle source's ``world``, read each frame). World space: metres, +Y up. The box is the
simulation's domain: its floor is drawn as part of an unbounded ground plane (ending 40 m
out), its four walls as a cut-away display case (a wall is drawn only where its inside faces
the viewer), and it has no lid. The walls receive shadows
but cast none: the case is open to the sun. Colours are linear RGB; ``light_color`` is the
sun's colour, each channel 0..1 (the light buffer stores 1 - transmitted light, so it must not
exceed 1); ``sun_intensity`` scales it to HDR radiance.

The default shot is lit from behind and to the side, low (a three-quarter back light): the
smoke's lit rim and forward-scattering glow face the camera together with its self-shadowed
body, and the case's far walls, dark and unlit from inside, are the backdrop the white smoke
stands against. :meth:`Scene.report` is the report's scene (the sun beside the viewer, light walls,
a tiled floor), for comparisons.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ..sim.params import Vec3, _vec3
from ..spec import Params, param


@dataclass
class Scene(Params):
    """Sun, sky and colours. ``light_direction`` points TOWARD the sun (world, any length;
    stored as a unit vector)."""

    CHECKS = {Vec3: _vec3}
    SECTION = "light"

    light_direction: Vec3 = param((-0.537, 0.447, -0.716), key="light.direction",
                                  unit="dimensionless",
                                  doc="toward the sun, world space, any length")
    light_color: Vec3 = param((1.0, 0.93, 0.8), key="light.color", unit="linear RGB", low=0.0,
                              high=1.0, doc="the sun's colour")
    sun_intensity: float = param(1.8, key="light.intensity", unit="dimensionless", low=0.0,
                                 high=1e4, doc="scales the sun's colour to HDR radiance")
    sun_angular_radius: float = param(2.0, unit="degrees", low=0.01, high=20.0,
                                      doc="the sun disc's radius (the real sun: 0.27; larger "
                                      "reads better)")
    sun_disc_intensity: float = param(40.0, unit="dimensionless", low=0.0, high=1e6,
                                      doc="the disc's HDR radiance, times the sun's colour")
    sky_zenith: Vec3 = param((0.12, 0.26, 0.62), unit="linear RGB", low=0.0, high=1e4,
                             doc="the sky's colour overhead")
    sky_horizon: Vec3 = param((0.55, 0.62, 0.74), unit="linear RGB", low=0.0, high=1e4,
                              doc="the sky's colour at the horizon")
    ambient: float = param(0.35, unit="dimensionless", low=0.0, high=100.0,
                           doc="sky light on surfaces and smoke, a fraction of the sky's colour")
    fog_start: float = param(10.0, unit="m", low=0.0, high=1e4,
                             doc="from the camera, where the ground starts fading into the "
                             "horizon")
    ground_color: Vec3 = param((0.42, 0.40, 0.37), key="materials.ground", unit="linear RGB",
                               low=0.0, high=1.0, doc="the ground plane and the box floor")
    wall_color: Vec3 = param((0.13, 0.14, 0.16), key="materials.wall", unit="linear RGB",
                             low=0.0, high=1.0, doc="the box walls, the smoke's backdrop")
    sphere_color: Vec3 = param((0.75, 0.30, 0.22), key="materials.sphere", unit="linear RGB",
                               low=0.0, high=1.0, doc="the spheres")
    smoke_color: Vec3 = param((0.85, 0.85, 0.88), key="materials.smoke", unit="linear RGB",
                              low=0.0, high=1.0, doc="the smoke's albedo")
    steam_color: Vec3 = param((0.95, 0.96, 0.98), key="materials.steam", unit="linear RGB",
                              low=0.0, high=1.0, doc="the steam material's albedo: white vapour")
    soot_color: Vec3 = param((0.07, 0.065, 0.06), key="materials.soot", unit="linear RGB",
                             low=0.0, high=1.0, doc="soot's albedo (and cooled fire's): dark, "
                             "absorbing")
    ground_tiles: bool = param(False, key="materials.floor_tiles", unit="switch",
                               doc="10 cm tiles on the box's floor (to measure shadows)")
    ground_fade: bool = param(True, key="materials.ground_fade", unit="switch",
                              doc="the far ground fades all the way into the sky before the "
                              "ground plane ends, so no second horizon shows (the report's "
                              "scene: off)")
    def _check(self) -> None:
        norm = math.sqrt(sum(x * x for x in self.light_direction))
        if not norm > 1e-12:
            raise self._bad("light_direction", "has no direction")
        if abs(norm - 1.0) > 1e-12:  # a unit vector stays as it is: a dump reads back equal
            object.__setattr__(self, "light_direction",
                               tuple(x / norm for x in self.light_direction))

    @classmethod
    def default(cls) -> Scene:
        """A low sun behind and beside the default camera."""
        return cls()

    @classmethod
    def report(cls, **changes) -> Scene:
        """The report's scene (around its box and spheres, ``SimParams.report_model()``): the
        sun about 38 degrees off its camera's back axis, light grey walls, a tiled floor."""
        report = dict(fog_start=4.0, light_direction=(0.8, 0.36, 0.3),
                      wall_color=(0.50, 0.52, 0.56), ground_tiles=True, ground_fade=False)
        return cls(**{**report, **changes})

    @classmethod
    def seed(cls, **changes) -> Scene:
        """Deprecated name of :meth:`report`."""
        warnings.warn("Scene.seed() is now Scene.report()", DeprecationWarning, stacklevel=2)
        return cls.report(**changes)

    @classmethod
    def from_sim_params(cls, params, **overrides) -> Scene:
        """Deprecated: a scene no longer holds the box and spheres (the particle source's
        ``world`` does); the Scene of ``overrides``."""
        warnings.warn("Scene.from_sim_params(): the box and spheres are the particle "
                      "source's world; use Scene(**overrides)", DeprecationWarning, stacklevel=2)
        return cls(**overrides)

    def with_(self, **changes) -> Scene:
        """Deprecated name of :meth:`replace`."""
        warnings.warn("Scene.with_() is now Scene.replace()", DeprecationWarning, stacklevel=2)
        return self.replace(**changes)

    def validated(self) -> Scene:
        """A checked copy, after fields were set by hand (ParameterError if unusable)."""
        return self.replace()
