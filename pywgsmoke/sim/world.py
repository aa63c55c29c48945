"""World: the colliders the smoke meets, as the simulation has them now.

The simulation owns them (SimParams' domain and spheres, the spheres moved along their paths or
by ``Simulation.move_sphere``); the renderer reads a particle source's ``world`` each frame and
draws the box and the spheres where they are. World space: metres, +Y up.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..errors import ParameterError
from .params import MAX_SPHERES, SimParams, Spheres, Vec3, _spheres, _vec3


@dataclass(frozen=True)
class World:
    """The box (``box_min``..``box_max``, world m; ``open_top``: no lid, smoke rising through
    the top is removed) and the spheres (((x, y, z), radius) each, world m)."""

    box_min: Vec3
    box_max: Vec3
    open_top: bool
    spheres: Spheres

    def __post_init__(self):
        for name in ("box_min", "box_max"):
            object.__setattr__(self, name, _vec3(name, getattr(self, name)))
        if not all(a < b for a, b in zip(self.box_min, self.box_max)):
            raise ParameterError(f"box_min={self.box_min}: must be below box_max="
                                 f"{self.box_max} on every axis")
        object.__setattr__(self, "spheres", _spheres("spheres", self.spheres))
        if len(self.spheres) > MAX_SPHERES:
            raise ParameterError(f"spheres: {len(self.spheres)} given, at most {MAX_SPHERES}")
        object.__setattr__(self, "open_top", bool(self.open_top))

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
        return cls(tuple(params.domain_min), tuple(params.domain_max), bool(params.open_top),
                   tuple(params.spheres if spheres is None else spheres))
