"""World: the colliders the smoke meets, as the simulation has them now.

The simulation owns them (SimParams' domain and spheres, the spheres moved along their paths or
by ``Simulation.move_sphere``); the renderer reads a particle source's ``world`` each frame and
draws the box and the spheres where they are. World space: metres, +Y up.
"""

from __future__ import annotations

from dataclasses import dataclass

from .params import SimParams, Spheres, Vec3


@dataclass(frozen=True)
class World:
    """The box (``box_min``..``box_max``, world m; ``open_top``: no lid, smoke rising through
    the top is removed) and the spheres (((x, y, z), radius) each, world m)."""

    box_min: Vec3
    box_max: Vec3
    open_top: bool
    spheres: Spheres

    @classmethod
    def of(cls, params: SimParams, spheres: Spheres | None = None) -> World:
        """The world of ``params``, with its spheres where ``spheres`` puts them (default:
        where the parameters place them)."""
        return cls(tuple(params.domain_min), tuple(params.domain_max), bool(params.open_top),
                   tuple(params.spheres if spheres is None else spheres))
