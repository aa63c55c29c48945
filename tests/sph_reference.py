"""A float64 numpy reference of the simulation stages, written straight from the equations.

Brute force over all pairs (small inputs only), independent of the GPU code's grid and
neighbour search, so the two can be compared.
"""

from __future__ import annotations

import math

import numpy as np

from pywgsmoke.sim.params import SimParams


def pair_table(pos: np.ndarray, h: float):
    """r_ij = x_i - x_j, |r_ij| and the mask r < h (self included) for every pair."""
    rij = pos[:, None, :] - pos[None, :, :]
    r = np.sqrt((rij**2).sum(-1))
    return rij, r, r < h


def density(pos: np.ndarray, p: SimParams) -> np.ndarray:
    """Eq. 2 with the self term: rho_i = sum_j m W_poly6(r_ij, h)."""
    h = p.smoothing_radius
    _, r, near = pair_table(pos.astype(np.float64), h)
    w = 315.0 / (64.0 * math.pi * h**9) * np.where(near, (h * h - r * r) ** 3, 0.0)
    return p.particle_mass * w.sum(axis=1)


def pressure(rho: np.ndarray, p: SimParams) -> np.ndarray:
    """Eq. 6, clamped at zero when p.clamp_pressure."""
    out = p.stiffness * (rho - p.rest_density)
    return np.maximum(out, 0.0) if p.clamp_pressure else out


def internal_force(pos, vel, rho, prs, p: SimParams) -> np.ndarray:
    """Eqs. 5 and 8: symmetrised pressure force plus viscosity force, N/m^3."""
    h, m, mu = p.smoothing_radius, p.particle_mass, p.viscosity
    pos = pos.astype(np.float64)
    vel = vel.astype(np.float64)
    rij, r, near = pair_table(pos, h)
    np.fill_diagonal(near, False)
    c = 45.0 / (math.pi * h**6)
    safe_r = np.where(r > 0, r, 1.0)
    grad = -c * ((h - r) ** 2 / safe_r)[..., None] * rij  # grad W_spiky(r_ij)
    grad = np.where(near[..., None], grad, 0.0)
    coef_p = (prs[:, None] + prs[None, :]) / (2.0 * rho[None, :])
    f_p = -(m * coef_p[..., None] * grad).sum(axis=1)
    lap = np.where(near, c * (h - r), 0.0)
    dv = vel[None, :, :] - vel[:, None, :]  # v_j - v_i
    f_v = mu * (m * (lap / rho[None, :])[..., None] * dv).sum(axis=1)
    return f_p + f_v


def heat_rate(pos, rho, temperature, p: SimParams) -> np.ndarray:
    """The heat mixing between neighbours, K/s: dT'_i/dt = alpha sum_j m (T'_j - T'_i) / rho_j
    lap W_visc(r_ij) over j != i within h (the viscosity term of eq. 8 with T' for v)."""
    return heat_mixing(pos, rho, temperature, p)[0]


def heat_mixing(pos, rho, temperature, p: SimParams):
    """(rate, relaxation rate k): the mixing's dT'_i/dt (K/s) and k_i (1/s), the rate T'_i
    relaxes toward the weighted mean of its neighbours and of the ambient air that fills the
    rest of its kernel: weights m / rho_j lap W_visc(r_ij) for the neighbours, alpha times
    them summed; the air's the shortfall of that sum from 15 / h^2 less the particle's own
    share m / rho0 lap W_visc(0), times entrainment."""
    h, m = p.smoothing_radius, p.particle_mass
    _, r, near = pair_table(pos.astype(np.float64), h)
    np.fill_diagonal(near, False)
    coef = 45.0 / (math.pi * h**6)
    lap = np.where(near, coef * (h - r), 0.0) * m / rho[None, :]
    t = np.asarray(temperature, np.float64)
    weight = lap.sum(axis=1)
    full = 15.0 / h**2 - m / p.rest_density * coef * h
    air = p.entrainment * np.maximum(full - weight, 0.0)
    ambient = ambient_temperature(np.asarray(pos)[:, 1], p)
    rate = p.heat_mixing * ((lap * (t[None, :] - t[:, None])).sum(axis=1)
                            + air * (ambient - t))
    return rate, p.heat_mixing * (weight + air)


def heat_change(pos, rho, temperature, p: SimParams, dt: float) -> np.ndarray:
    """A step's change of T' by the mixing (K), exact over ``dt`` for each particle's
    relaxation toward its neighbours' mean: dt rate (1 - e^(-k dt)) / (k dt)."""
    rate, k = heat_mixing(pos, rho, temperature, p)
    x = k * dt
    safe = np.where(x > 0, x, 1.0)
    return dt * rate * np.where(x > 0, -np.expm1(-safe) / safe, 1.0)


def ambient_temperature(y, p: SimParams) -> np.ndarray:
    """The ambient air's excess over the ground air at world heights ``y`` (m), K: 0 below
    inversion_height, inversion_lapse (y - inversion_height) above it."""
    return p.inversion_lapse * np.maximum(np.asarray(y, np.float64) - p.inversion_height, 0.0)


def cooled(temperature, pos, p: SimParams, dt: float) -> np.ndarray:
    """Temperatures (K over the ground air) after a step of Newton's cooling toward the
    ambient air at the step's start positions ``pos`` (world m)."""
    ambient = ambient_temperature(np.asarray(pos)[:, 1], p)
    return ambient + (np.asarray(temperature, np.float64) - ambient) * np.exp(-p.cooling * dt)


def integrate(pos, vel, rho, force, p: SimParams, dt: float, temperature=None,
              time: float = 0.0):
    """Buoyancy + wind, Euler (v first, then x with the new v), spheres, then box walls;
    beyond the report's model the heat's Boussinesq buoyancy (``temperature``, K over the
    ground air, at the step's start, against the stratified ambient at the start positions)
    and the drag toward the air (wind_velocity and gusts at the step's middle, turbulence at
    the particle, for a step starting at ``time``).

    Returns (position, velocity) before any particle is killed.
    """
    from noise_reference import turbulence_of

    from pywgsmoke.sim.air import air_velocity

    g = np.asarray(p.gravity)
    ext = p.buoyancy * (rho - p.rest_density)[:, None] * g[None, :] + np.asarray(p.wind)
    air = np.broadcast_to(air_velocity(p, time + 0.5 * dt), pos.shape).astype(np.float64)
    if p.turbulence > 0:
        air = air + turbulence_of(p, pos, time)
    acc = (force + ext) / rho[:, None] + p.air_drag * (air - vel.astype(np.float64))
    if temperature is not None:
        excess = np.asarray(temperature, np.float64) - ambient_temperature(pos[:, 1], p)
        acc -= g[None, :] * (p.thermal_expansion * excess)[:, None]
    v = vel.astype(np.float64) + dt * acc
    x = pos.astype(np.float64) + dt * v
    gap = 1e-5
    e = p.restitution
    for center, radius in p.spheres:
        c = np.asarray(center)
        d = x - c
        dist = np.linalg.norm(d, axis=1)
        hit = dist < radius
        n = d[hit] / dist[hit, None]
        x[hit] = c + n * (radius + gap)
        vn = (v[hit] * n).sum(axis=1)
        into = vn < 0
        v_hit = v[hit]
        v_hit[into] -= (1 + e) * vn[into, None] * n[into]
        v[hit] = v_hit
    lo = np.asarray(p.domain_min) + gap
    hi = np.asarray(p.domain_max) - gap
    for axis in range(3):
        below = x[:, axis] < lo[axis]
        x[below, axis] = lo[axis]
        v[below, axis] = np.where(v[below, axis] < 0, -e * v[below, axis], v[below, axis])
        above = x[:, axis] > hi[axis]
        x[above, axis] = hi[axis]
        v[above, axis] = np.where(v[above, axis] > 0, -e * v[above, axis], v[above, axis])
    return x, v


def cell_index(pos: np.ndarray, p: SimParams, grid) -> np.ndarray:
    """Linear cell index x + nx (y + ny z) in the fitted ``grid`` (Simulation.read_grid) of
    positions inside it: cells of grid.cell_size on the lattice from domain_min, less grid.lo.
    """
    dims = np.asarray(grid.dims)
    c = np.floor((pos.astype(np.float64) - np.asarray(p.domain_min)) / grid.cell_size)
    c = np.clip(c.astype(np.int64) - np.asarray(grid.lo), 0, dims - 1)
    return (c[:, 0] + dims[0] * (c[:, 1] + dims[1] * c[:, 2])).astype(np.uint32)


def random_block(n: int, p: SimParams, center, seed: int = 0):
    """n particles uniformly at random in a cube at the report's number density (m / rho0 each),
    centred on ``center``; zero velocity."""
    rng = np.random.default_rng(seed)
    side = (n * p.particle_mass / p.rest_density) ** (1.0 / 3.0)
    pos = np.asarray(center) + (rng.random((n, 3)) - 0.5) * side
    return pos.astype(np.float32)
