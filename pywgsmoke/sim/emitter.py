"""Emission bookkeeping on the CPU: how many particles a step emits.

The emitter is a disc (centre, radius) perpendicular to its velocity. The seed's pattern emits
*layers*: every lattice point of the disc at once, then the next layer one interval later.
With the layers one lattice spacing apart (``SimParams.rest_emit_rate``) fresh smoke sits at
rest spacing: the seed warns that closer blows the simulation apart and farther forms clumps.
The stream pattern emits the same mean rate continuously: each particle at a random point of
the disc and a random moment of its step, which leaves no layers to be seen. The GPU
(``wgsl/sim/emit.wgsl``) turns the counts computed here into particles; positions depend only
on the seed and the particle's serial number, so the same seed gives the same smoke.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def disc_lattice(radius: float, spacing: float) -> np.ndarray:
    """Square-lattice points (u, v) of ``spacing`` inside a disc of ``radius``, metres, in the
    disc's own plane; always at least the centre. Shape (n, 2), float32, sorted by radius."""
    n = int(math.floor(radius / spacing))
    ticks = np.arange(-n, n + 1, dtype=np.float64) * spacing
    u, v = np.meshgrid(ticks, ticks, indexing="ij")
    pts = np.stack([u.ravel(), v.ravel()], axis=1)
    r2 = (pts**2).sum(axis=1)
    pts = pts[r2 <= radius * radius * (1 + 1e-9)]
    order = np.lexsort((pts[:, 1], pts[:, 0], (pts**2).sum(axis=1)))
    return pts[order].astype(np.float32)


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
    """What one step emits: ``count`` particles (whole layers), the serial number of the first,
    the age of the first (oldest) layer at the end of the step, and the interval between
    layers (both in s)."""

    count: int
    serial: int
    age0: float
    interval: float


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

    def advance(self, dt: float) -> EmissionStep:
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


class StreamClock:
    """Turns simulated time into a continuous stream at ``rate`` particles per second: each
    step emits the whole particles its time holds, the fraction carried to the next (the GPU
    spreads each step's particles over the step's time and the emitter's disc)."""

    def __init__(self, rate: float, capacity: int):
        self.rate = float(rate)
        self.capacity = int(capacity)
        self.interval = math.inf  # no layers
        self.reset()

    def reset(self) -> None:
        self.carry = 0.0
        self.serial = 0
        self.since_layer = 0.0

    def advance(self, dt: float) -> EmissionStep:
        if self.rate <= 0:
            return EmissionStep(0, self.serial, 0.0, math.inf)
        self.carry += self.rate * dt
        count = int(self.carry)
        self.carry -= count
        count = min(count, self.capacity)
        step = EmissionStep(count, self.serial, 0.0, math.inf)
        self.serial = (self.serial + count) & 0xFFFFFFFF
        return step


def make_clock(params, points_per_layer: int, capacity: int):
    """The emission clock of ``params.emit_pattern``: layers of the lattice, or a stream."""
    if params.emit_pattern == "stream":
        return StreamClock(params.emit_rate, capacity)
    return EmissionClock(params.emit_rate, points_per_layer, capacity)
