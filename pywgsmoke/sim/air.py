"""The ambient air on the CPU, per step: the wind with its gusts, and which two noise fields
the GPU's turbulence blends (wgsl/sim/noise.wgsl). Both are pure functions of the simulated
time and the seed, so the same seed gives the same air."""

from __future__ import annotations

import math

import numpy as np

from .params import SimParams

_MASK = 0xFFFFFFFF


def pcg(v):
    """The PCG hash of wgsl/sim/common.wgsl (Jarzynski & Olano 2020) on u32, scalar or numpy
    array (uint32 arithmetic wrapping as on the GPU)."""
    v = np.asarray(v, dtype=np.uint64) & _MASK
    state = (v * 747796405 + 2891336453) & _MASK
    word = (((state >> ((state >> 28) + 4)) ^ state) * 277803737) & _MASK
    out = ((word >> 22) ^ word) & _MASK
    return out.astype(np.uint32)


def _unit(bits) -> float:
    """Uniform in [0, 1) from 24 random bits (the GPU's ``unit``)."""
    return float(int(bits) >> 8) / 16777216.0


def _smooth_value(t: float, stream: int) -> float:
    """Smooth 1D value noise in [-1, 1]: random values at whole t, blended by a quintic (its
    first and second derivatives continuous, so a gust rises and falls without jerks)."""
    i = math.floor(t)
    f = t - i
    a, b = (2.0 * _unit(pcg(int(k) + int(pcg(stream)))) - 1.0 for k in (i, i + 1))
    w = f * f * f * (f * (f * 6.0 - 15.0) + 10.0)
    return a + (b - a) * w


def air_velocity(params: SimParams, time: float) -> np.ndarray:
    """The air's velocity at ``time`` (s) apart from its turbulence, m/s: the wind and a
    horizontal gust of amplitude ``params.gust`` varying over ``params.gust_period``."""
    wind = np.asarray(params.wind_velocity, dtype=np.float64)
    if params.gust == 0.0:
        return wind
    t = time / params.gust_period
    seed = params.seed & _MASK
    gx = _smooth_value(t, seed ^ 0x47555354)
    gz = _smooth_value(t + 0.5, seed ^ 0x57494e44)
    return wind + params.gust * np.array([gx, 0.0, gz])


def noise_fields(params: SimParams, time: float) -> tuple[int, int, float, float]:
    """(seed0, seed1, weight0, weight1): the two noise fields the turbulence blends at
    ``time`` (s). Each lasts ``turbulence_period``; the next fades in over it with a smooth
    weight, both weights scaled so the blend's variance stays that of one field (two
    independent fields a and b mix as sqrt(w0^2 + w1^2))."""
    tau = max(time, 0.0) / params.turbulence_period
    k = math.floor(tau)
    f = tau - k
    b = f * f * (3.0 - 2.0 * f)
    norm = math.sqrt((1.0 - b) ** 2 + b * b)
    base = int(pcg(params.seed & _MASK)) ^ 0x5eed
    seeds = [int(pcg((k + j) + base)) for j in (0, 1)]
    return seeds[0], seeds[1], (1.0 - b) / norm, b / norm
