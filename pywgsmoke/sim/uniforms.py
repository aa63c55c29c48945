"""SimUniforms, the uniform block every simulation kernel reads (``wgsl/sim/common.wgsl``):
the parameters' part made once per set of parameters, the step's own fields filled in."""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from .air import air_velocity, noise_fields
from .emitter import EmissionStep, disc_basis
from .layout import SIM_UNIFORMS_DTYPE
from .params import SimParams


def kernel_constants(h: float) -> dict[str, float]:
    """Normalisations of the SPH kernels for support ``h`` (m), in float64."""
    return {
        "poly6": 315.0 / (64.0 * math.pi * h**9),
        "spiky_grad": 45.0 / (math.pi * h**6),
        "visc_lap": 45.0 / (math.pi * h**6),
    }


def heat_air_weight(p: SimParams) -> float:
    """The weight of the ambient air in the heat mixing's sum sum_j (h - r_ij) / rho_j (m^4/kg)
    for a particle whose kernel holds no smoke (before ``entrainment``): the integral of
    lap W_visc over the kernel's support, 15 / h^2, less the share a particle's own volume
    m / rho0 takes of it at its centre, in the sum's units (docs/physics.md). A particle amid
    smoke at rest sums about this much and mixes with no air."""
    h, m = p.smoothing_radius, p.particle_mass
    full = 15.0 / h**2 / (m * kernel_constants(h)["visc_lap"])
    return max(full - h / p.rest_density, 0.0)


def self_density(mass: float, h: float) -> float:
    """The density eq. 2 gives a particle alone, kg/m^3: its own kernel at 0, m W(0)."""
    return mass * kernel_constants(h)["poly6"] * h**6


#: SimUniforms fields that are the SimParams attribute of the same name (same unit and
#: meaning). ``dt`` is the step's own, ``seed`` its u32 and ``emit_spacing`` None-able in
#: SimParams (the uniform holds the lattice spacing), so those are filled below.
_PARAMETERS = {f.name for f in fields(SimParams)} | {
    name for name, value in vars(SimParams).items() if isinstance(value, property)}
COPIED = tuple(name for name in SIM_UNIFORMS_DTYPE.names
               if name in _PARAMETERS and name not in ("dt", "seed", "emit_spacing"))


def parameter_block(p: SimParams, capacity: int, layer_points: int) -> np.ndarray:
    """The fields of SimUniforms that follow from the parameters alone (a numpy struct of 60
    fields and the emitter's basis cost 0.1 ms: made once per set of parameters)."""
    u = np.zeros((), SIM_UNIFORMS_DTYPE)
    for name in COPIED:
        u[name] = getattr(p, name)
    h = p.smoothing_radius
    _, eu, ev = disc_basis(p.emit_velocity)
    u["cell_reach"] = p.cells_per_h
    # The grid's lattice starts at the box's lower corner (grid_fit offsets it by whole cells).
    u["base_cell"] = p.cell_size
    u["grid_origin"] = u["box_min"] = p.domain_min
    u["box_max"] = p.domain_max
    u["h"], u["h2"] = h, h * h
    for name, value in kernel_constants(h).items():
        u[name] = value
    u["capacity"] = capacity
    u["emitter_center"] = p.emitter_position
    u["emitter_velocity"] = p.emit_velocity
    u["emitter_u"], u["emitter_v"] = eu, ev
    u["seed"] = p.seed & 0xFFFFFFFF
    u["emit_layer_points"] = layer_points
    u["emit_spacing"] = p.lattice_spacing
    u["emit_cos_spread"] = math.cos(math.radians(p.emit_spread))
    u["noise_frequency"] = 1.0 / p.turbulence_scale
    u["heat_air_weight"] = heat_air_weight(p)
    return u


def step_block(base: np.ndarray, p: SimParams, time: float, dt: float,
               emission: EmissionStep) -> np.ndarray:
    """``base`` (from :func:`parameter_block`) with one step's fields: dt (s), what the step
    emits, and the air of the step starting at ``time`` (s): its wind and gust (taken at the
    step's middle), its turbulence's two fields, its cooling and dissipation factors."""
    # A copy of a struct with padding leaves the padding as it found it: start from zeros.
    u = np.zeros((), base.dtype)
    u[()] = base
    u["dt"] = dt
    u["air_velocity"] = air_velocity(p, time + 0.5 * dt)
    seed0, seed1, w0, w1 = noise_fields(p, time)
    u["noise_seed0"], u["noise_seed1"] = seed0, seed1
    u["noise_weight0"], u["noise_weight1"] = w0, w1
    u["cooling_factor"] = math.exp(-p.cooling * dt)
    u["smoke_factor"] = math.exp(-p.dissipation * dt)
    u["emit_count"], u["emit_serial"] = emission.count, emission.serial & 0xFFFFFFFF
    u["emit_age0"] = emission.age0
    u["emit_cut"] = min(emission.cut, 0xFFFFFFFF)
    u["emit_layer_interval"] = min(emission.interval, 3.0e38)
    return u
