"""Emission bookkeeping on the CPU: how many particles a step emits.

The emitter is a disc (centre, radius) perpendicular to its velocity. The report's pattern emits
*layers*: every lattice point of the disc at once, then the next layer one interval later.
With the layers one lattice spacing apart (``SimParams.rest_emit_rate``) fresh smoke sits at
rest spacing: the report warns that closer blows the simulation apart and farther forms clumps.
The stream pattern emits the same mean rate continuously: each particle at a random point of
the disc and a random moment of its step, which leaves no layers to be seen. The GPU
(``wgsl/sim/emit.wgsl``) turns the counts computed here into particles; positions depend only
on the seed and the particle's serial number, so the same seed gives the same smoke.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lattice import disc_lattice
from .layout import EMITTER_DTYPE
from .params import EMITTER_SHAPES, MAX_EMITTERS

#: Bumps of an emitter's lobe field (Emitter.lobes; emit.wgsl's lobe_field), of alternating
#: sign, and each bump's kappa in exp(kappa (d . a - 1)).
LOBE_COUNT = 6
LOBE_SHARPNESS = 3.0


def lobe_seed(seed: int, position) -> int:
    """The hash an emitter's lobe directions are drawn from (emit.wgsl), from the seed and the
    emitter's place (world m): the same seed gives the same lobes, and emitters at one place
    (an explosion's core and shell) bulge into the same ones."""
    from .air import pcg

    h = pcg(int(seed) ^ 0x10BE5)
    for bits in np.asarray(position, np.float32).view(np.uint32):
        h = pcg((int(h) ^ int(bits)) & 0xFFFFFFFF)
    return int(h)

__all__ = ["disc_lattice"]  # its home is .lattice; the emission's users find it here too


def disc_basis(direction) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit axis along ``direction`` and two unit vectors spanning the plane perpendicular."""
    axis = np.asarray(direction, dtype=np.float64)
    norm = np.linalg.norm(axis)
    axis = axis / norm if norm > 0 else np.array([0.0, 1.0, 0.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    return axis, u, v


@dataclass
class EmissionStep:
    """What one step emits: ``count`` particles (whole layers, or all emitters' together), the
    serial number of the first (layers), the age of the first (oldest) layer at the end of the
    step and the interval between layers (both in s), and for a stream the emitters' records
    (``layout.EMITTER_DTYPE``)."""

    count: int
    serial: int
    age0: float
    interval: float
    emitters: np.ndarray | None = None
    cut: int = 0  # particles wanted beyond the pool's size (never dispatched: dropped)


class EmissionClock:
    """Turns simulated time into whole emitted layers at ``rate`` particles per second."""

    def __init__(self, rate: float, points_per_layer: int, capacity: int):
        self.rate = float(rate)
        self.points = int(points_per_layer)
        self.capacity = int(capacity)
        self.interval = self.points / self.rate if self.rate > 0 else math.inf
        self.reset()

    def reset(self) -> None:
        self.since_layer = self.interval if self.rate > 0 else 0.0  # first layer at once
        self.serial = 0

    def continue_from(self, other) -> None:
        """Go on where ``other`` (the emission before a change of parameters) was."""
        if isinstance(other, EmissionClock):
            self.since_layer = min(other.since_layer, self.interval)
            self.serial = other.serial

    def advance(self, dt: float, time: float = 0.0) -> EmissionStep:
        """The layers whose emission time falls in this step of ``dt`` seconds."""
        if self.rate <= 0:
            return EmissionStep(0, self.serial, 0.0, math.inf)
        self.since_layer += dt
        layers = int(self.since_layer // self.interval)
        self.since_layer -= layers * self.interval
        # More layers than the pool holds would only be thrown away.
        layers = min(layers, max(1, self.capacity // max(self.points, 1)))
        count = layers * self.points
        # The newest layer left the disc since_layer ago, the oldest (layers - 1) intervals
        # before it.
        age0 = self.since_layer + (layers - 1) * self.interval if layers else 0.0
        step = EmissionStep(count, self.serial, age0, self.interval)
        self.serial = (self.serial + count) & 0xFFFFFFFF
        return step


class StreamEmission:
    """Every emitter's particles of a step, as a continuous stream (SimParams.emitter_list):
    each emitter's rate with the fraction of a particle carried to the next step, its bursts in
    the step their time falls in, its centre where its path or orbit has it at the step's start
    and end. The GPU (``wgsl/sim/emit.wgsl``) places each particle at a random point of its
    emitter's shape and a random moment of the step (a burst's all at the burst's moment)."""

    interval = math.inf  # no layers
    since_layer = 0.0

    def __init__(self, emitters, capacity: int, seed: int = 0):
        self.emitters = tuple(emitters)
        self.capacity = int(capacity)
        # Each emitter's lobe directions: fixed by the seed and its place, hashed once.
        self.lobe_seeds = [lobe_seed(seed, e.position) for e in self.emitters]
        self.reset()

    def reset(self) -> None:
        self.carry = [0.0] * len(self.emitters)
        self.serials = [0] * len(self.emitters)
        self.serial = 0

    def continue_from(self, other) -> None:
        """Go on where ``other`` (the emission before a change of parameters) was."""
        if isinstance(other, StreamEmission) and len(other.emitters) == len(self.emitters):
            self.carry, self.serials = list(other.carry), list(other.serials)

    def advance(self, dt: float, time: float = 0.0) -> EmissionStep:
        records = np.zeros(MAX_EMITTERS, EMITTER_DTYPE)
        end = time + dt
        first = cut = 0
        for i, e in enumerate(self.emitters):
            self.carry[i] += e.rate * dt
            steady = int(self.carry[i])
            self.carry[i] -= steady
            fired = [(t, n) for t, n in e.bursts if time <= t < end]
            burst = sum(n for _, n in fired)
            wanted = steady + burst
            count = min(wanted, self.capacity - first)
            cut += wanted - count
            r = records[i]
            r["center0"], r["center1"] = e.center_at(time), e.center_at(end)
            r["shape"] = EMITTER_SHAPES.index(e.shape)
            r["first"], r["count"], r["burst"] = first, count, min(burst, count)
            _, axis_u, axis_v = disc_basis(e.velocity)
            r["axis_u"], r["axis_v"] = axis_u, axis_v
            r["velocity"], r["outward"] = e.velocity, e.outward
            r["size"], r["radius"] = e.size, e.radius
            r["cos_spread"] = math.cos(math.radians(e.spread))
            r["burst_age"] = end - fired[-1][0] if fired else 0.0
            r["temperature"], r["material"] = e.temperature, e.material_index
            r["lifetime"], r["lifetime_jitter"] = e.lifetime, e.lifetime_jitter
            r["serial"] = self.serials[i]
            r["lobes"], r["lobe_seed"] = e.lobes, self.lobe_seeds[i]
            self.serials[i] = (self.serials[i] + count) & 0xFFFFFFFF
            first += count
        return EmissionStep(first, 0, 0.0, math.inf, records, cut)


def make_clock(params, points_per_layer: int, capacity: int):
    """The emission of ``params``: the report's lattice layers (its single emitter), or every
    emitter's stream."""
    if params.emit_pattern == "lattice" and not params.emitters:
        return EmissionClock(params.emit_rate, points_per_layer, capacity)
    return StreamEmission(params.emitter_list, capacity, params.seed)
