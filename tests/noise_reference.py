"""A float64 numpy twin of wgsl/sim/noise.wgsl: gradient noise with its gradient and the curl
noise built on it, written from the same formulas (Perlin noise with quintic interpolation;
Bridson's curl of a ramped potential) with the same integer hashes, so the GPU's field can be
compared with it point by point."""

from __future__ import annotations

import numpy as np

from pywgsmoke.sim.air import pcg

COMPONENT_SEEDS = (0, 0x9E3779B9, 0x3C6EF372)
_CORNERS = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0, 0, 1), (1, 0, 1), (0, 1, 1),
            (1, 1, 1)]


def lattice_gradient(cell: np.ndarray, seed: int) -> np.ndarray:
    """(n, 3) gradients in [-1, 1]^3 for integer lattice points ``cell`` (n, 3)."""
    c = cell.astype(np.int64) & 0xFFFFFFFF
    h = pcg(c[:, 0] + pcg(c[:, 1] + pcg(c[:, 2] + (seed & 0xFFFFFFFF)).astype(np.int64)
                          ).astype(np.int64)).astype(np.int64)
    bits = np.stack([h & 1023, (h >> 10) & 1023, (h >> 20) & 1023], axis=1)
    return bits * (2.0 / 1023.0) - 1.0


def gradient_noise(p: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(value (n,), gradient (n, 3)) of the noise at points ``p`` (n, 3), noise units."""
    p = np.asarray(p, np.float64)
    cell = np.floor(p)
    f = p - cell
    w = f**3 * (f * (f * 6.0 - 15.0) + 10.0)
    dw = 30.0 * f**2 * (f * (f - 2.0) + 1.0)
    value = np.zeros(len(p))
    gradient = np.zeros_like(p)
    for corner in _CORNERS:
        c = np.asarray(corner, np.float64)
        g = lattice_gradient(cell + c, seed)
        d = f - c
        # The corner's trilinear weight in the quintic w, and its derivative.
        weights = np.where(c == 1, w, 1.0 - w)
        dweights = np.where(c == 1, dw, -dw)
        k = weights.prod(axis=1)
        v = (g * d).sum(axis=1)
        value += k * v
        gradient += k[:, None] * g
        for axis in range(3):
            others = np.delete(weights, axis, axis=1).prod(axis=1)
            gradient[:, axis] += dweights[:, axis] * others * v
    return value, gradient


def _ramp(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.clip(s, 0.0, 1.0)
    ramp = 15.0 / 8.0 * t - 10.0 / 8.0 * t**3 + 3.0 / 8.0 * t**5
    slope = np.where((s > 0) & (s < 1), 15.0 / 8.0 * (1.0 - t * t) ** 2, 0.0)
    return ramp, slope


def turbulence(x: np.ndarray, amplitude: float, scale: float, seeds, weights,
               floor_y: float, spheres=()) -> np.ndarray:
    """The air's turbulent velocity (n, 3), m/s, at world points ``x`` (n, 3): the curl of
    the ramped potential of two blended fields (``seeds``, ``weights``)."""
    x = np.asarray(x, np.float64)
    p = x / scale
    psi = np.zeros_like(p)
    jac = np.zeros((len(p), 3, 3))  # jac[:, k] = gradient of component k
    for seed, weight in zip(seeds, weights):
        for k, offset in enumerate(COMPONENT_SEEDS):
            v, g = gradient_noise(p, (int(seed) + offset) & 0xFFFFFFFF)
            psi[:, k] += weight * v
            jac[:, k] += weight * g
    distance = x[:, 1] - floor_y
    away = np.tile([0.0, 1.0, 0.0], (len(x), 1))
    for center, radius in spheres:
        d = x - np.asarray(center)
        r = np.linalg.norm(d, axis=1)
        gap = r - radius
        nearer = gap < distance
        distance = np.where(nearer, gap, distance)
        away[nearer] = d[nearer] / np.maximum(r[nearer, None], 1e-300)
    ramp, slope = _ramp(distance / scale)
    curl = np.stack([jac[:, 2, 1] - jac[:, 1, 2], jac[:, 0, 2] - jac[:, 2, 0],
                     jac[:, 1, 0] - jac[:, 0, 1]], axis=1)
    return amplitude * (ramp[:, None] * curl + np.cross(slope[:, None] * away, psi))


def turbulence_of(params, x: np.ndarray, time: float) -> np.ndarray:
    """:func:`turbulence` for a SimParams at ``time`` (s), as a step starting then sees it."""
    from pywgsmoke.sim.air import noise_fields

    seed0, seed1, w0, w1 = noise_fields(params, time)
    return turbulence(x, params.turbulence, params.turbulence_scale, (seed0, seed1), (w0, w1),
                      params.domain_min[1], params.spheres)
