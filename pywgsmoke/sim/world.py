"""World: the colliders the smoke meets, as the simulation has them now.

The simulation owns them (SimParams' domain and spheres, the spheres moved along their paths or
by ``Simulation.move_sphere``); the renderer reads a particle source's ``world`` each frame and
draws the box and the spheres where they are. World space: metres, +Y up.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..errors import ParameterError
from .params import (
    MAX_SPHERES,
    WALLS,
    SimParams,
    Spheres,
    Vec3,
    _spheres,
    _vec3,
    release_corner,
    wall_mask,
)


@dataclass(frozen=True)
class World:
    """The box (``box_min``..``box_max``, world m), which of its faces are walls (``walls``, a
    name of ``params.WALLS``: smoke leaves through the others and is released
    ``release_distance`` m beyond them) and the spheres (((x, y, z), radius) each, world m)."""

    box_min: Vec3
    box_max: Vec3
    walls: str
    spheres: Spheres
    release_distance: float = 0.0

    def __post_init__(self):
        for name in ("box_min", "box_max"):
            object.__setattr__(self, name, _vec3(name, getattr(self, name)))
        if not all(a < b for a, b in zip(self.box_min, self.box_max)):
            raise ParameterError(f"box_min={self.box_min}: must be below box_max="
                                 f"{self.box_max} on every axis")
        object.__setattr__(self, "spheres", _spheres("spheres", self.spheres))
        if len(self.spheres) > MAX_SPHERES:
            raise ParameterError(f"spheres: {len(self.spheres)} given, at most {MAX_SPHERES}")
        if self.walls not in WALLS:
            raise ParameterError(f"walls={self.walls!r}: must be one of {', '.join(WALLS)}")
        distance = self.release_distance
        if isinstance(distance, bool) or not isinstance(distance, (int, float)) \
                or not 0 <= distance < float("inf"):
            raise ParameterError(f"release_distance={distance!r}: must be a number >= 0 (m)")
        object.__setattr__(self, "release_distance", float(distance))

    @property
    def wall_mask(self) -> int:
        """The walls as bits of ``params.FACES``."""
        return wall_mask(self.walls)

    @property
    def release_min(self) -> Vec3:
        """The release region's lower corner, world m (SimParams.release_min)."""
        return release_corner(self.box_min, self.walls, self.release_distance, -1)

    @property
    def release_max(self) -> Vec3:
        """Its upper corner, world m."""
        return release_corner(self.box_max, self.walls, self.release_distance, 1)

    @classmethod
    def default(cls) -> World:
        """The default scene's box and spheres (SimParams())."""
        return cls.of(SimParams())

    def replace(self, **changes) -> World:
        """A copy with some fields changed (checked again)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def of(cls, params: SimParams, spheres: Spheres | None = None) -> World:
        """The world of ``params``, with its spheres where ``spheres`` puts them (default:
        where the parameters place them)."""
        return cls(tuple(params.domain_min), tuple(params.domain_max), params.walls,
                   tuple(params.spheres if spheres is None else spheres),
                   params.release_distance)
