"""ParticleSet: a fixed particle state on the GPU, for tests, benchmarks and still images.

It has what the renderer reads from a Simulation: ``device``, ``particle_buffer``
(``capacity`` records of ``layout.PARTICLE_DTYPE``), ``capacity``, ``params`` with
``lifetime`` (s), ``smoothing_radius`` (m) and ``particle_mass`` (kg), and ``world``, the box
and spheres around the particles (:class:`pywgsmoke.sim.World`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import gpu
from ..sim.layout import PARTICLE_DTYPE
from ..sim.world import World


@dataclass(frozen=True)
class ParticleSetParams:
    lifetime: float = 10.0  # s: a particle with this much left is newborn
    smoothing_radius: float = 0.06  # m
    particle_mass: float = 5e-5  # kg: with the radius, the density of a particle alone


#: Seconds in the air a fixed state's particles have beyond the life they spent: past the
#: renderer's fade-in, as smoke that has been there a while.
SETTLED_AGE = 1.0

#: kg/m^3: the default scene's rest density, what a particle among neighbours has.
DENSITY = 0.59


class ParticleSet:
    """Particles at ``positions`` (N x 3, world m) with ``lifetimes`` left (s; <= 0 = dead slot).

    ``capacity`` (default N) may exceed N: the extra slots are dead. ``lifetimes`` defaults to
    the full ``lifetime`` (fully opaque). ``ages`` (s since emission) default to the life spent
    plus ``SETTLED_AGE``; ``velocities`` (m/s, N x 3) to 0; ``smoke`` (the visible amount,
    0..1) to 1; ``densities`` (kg/m^3, the SPH density the renderer's lone fade reads) to
    ``DENSITY``, a particle among neighbours at rest. ``world``: the box and spheres drawn
    around them (default ``World.default()``, the default scene's); an attribute that may be
    set. ``time``: the simulated time (s) the set stands for, which the renderer's detail noise
    follows (RenderParams.edge_detail); an attribute too.
    """

    def __init__(self, device, positions, lifetimes=None, *, capacity: int | None = None,
                 lifetime: float = 10.0, smoothing_radius: float = 0.06, ages=None,
                 velocities=None, smoke=None, materials=None, temperatures=None,
                 densities=None, world: World | None = None, time: float = 0.0):
        positions = np.asarray(positions, dtype=np.float32).reshape(-1, 3)
        n = len(positions)
        if lifetimes is None:
            lifetimes = np.full(n, lifetime, np.float32)
        lifetimes = np.asarray(lifetimes, dtype=np.float32).reshape(-1)
        if len(lifetimes) != n:
            raise ValueError(f"{len(lifetimes)} lifetimes for {n} positions")
        capacity = n if capacity is None else int(capacity)
        if capacity < n:
            raise ValueError(f"capacity={capacity} below the {n} particles given")
        self.device = device
        self.time = float(time)
        self.world = World.default() if world is None else world
        self.capacity = capacity
        self.params = ParticleSetParams(float(lifetime), float(smoothing_radius))
        pool = np.zeros(max(capacity, 1), PARTICLE_DTYPE)
        pool["position"][:n] = positions
        pool["lifetime"][:n] = lifetimes
        pool["smoke"][:n] = 1.0 if smoke is None else np.asarray(smoke, np.float32).reshape(-1)
        if ages is None:
            ages = np.maximum(lifetime - lifetimes, 0.0) + SETTLED_AGE
        pool["age"][:n] = np.asarray(ages, np.float32).reshape(-1)
        if velocities is not None:
            pool["velocity"][:n] = np.asarray(velocities, np.float32).reshape(-1, 3)
        if materials is not None:  # indices of pywgsmoke.sim.params.MATERIALS
            pool["material"][:n] = np.asarray(materials, np.uint32).reshape(-1)
        if temperatures is not None:  # K above the ambient air
            pool["temperature"][:n] = np.asarray(temperatures, np.float32).reshape(-1)
        pool["density"][:n] = DENSITY if densities is None else np.asarray(
            densities, np.float32).reshape(-1)
        self.particles = pool[:capacity]
        self.particle_buffer = gpu.upload(device, pool, label="particle set")

    @property
    def alive(self) -> int:
        return int(np.count_nonzero(self.particles["lifetime"] > 0))

    @classmethod
    def cloud(cls, device, n: int, center, radius: float, *, seed: int = 1, **kw) -> ParticleSet:
        """``n`` particles uniformly inside a ball (world m), reproducible by ``seed``."""
        rng = np.random.default_rng(seed)
        d = rng.normal(size=(n, 3))
        d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
        r = radius * rng.random(n) ** (1.0 / 3.0)
        pos = np.asarray(center, np.float64) + d * r[:, None]
        return cls(device, pos, **kw)

    @classmethod
    def column(cls, device, n: int, base, radius: float, height: float, *, seed: int = 1,
               lifetime: float = 10.0, **kw) -> ParticleSet:
        """A rising plume: ``n`` particles in a cylinder above ``base``, older higher up
        (lifetime left falls linearly with height), like the emitter's smoke."""
        rng = np.random.default_rng(seed)
        u = rng.random(n)
        ang = rng.random(n) * 2 * np.pi
        rad = radius * np.sqrt(rng.random(n)) * (1.0 + u)  # spreads as it rises
        pos = np.stack(
            [base[0] + rad * np.cos(ang), base[1] + u * height, base[2] + rad * np.sin(ang)], 1
        )
        lifetimes = lifetime * (1.0 - 0.9 * u)
        return cls(device, pos, lifetimes, lifetime=lifetime, **kw)
