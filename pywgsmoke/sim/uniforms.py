"""SimUniforms, the uniform block every simulation kernel reads (``wgsl/sim/common.wgsl``):
the parameters' part made once per set of parameters, the step's own fields filled in."""

from __future__ import annotations

import math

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


def self_density(mass: float, h: float) -> float:
    """The density eq. 2 gives a particle alone, kg/m^3: its own kernel at 0, m W(0)."""
    return mass * kernel_constants(h)["poly6"] * h**6


def parameter_block(p: SimParams, capacity: int, layer_points: int) -> np.ndarray:
    """The fields of SimUniforms that follow from the parameters alone (a numpy struct of 40
    fields and the emitter's basis cost 0.1 ms: made once per set of parameters)."""
    u = np.zeros((), SIM_UNIFORMS_DTYPE)
    h = p.smoothing_radius
    _, eu, ev = disc_basis(p.emit_velocity)
    u["domain_min"], u["domain_max"] = p.domain_min, p.domain_max
    u["cell_size"], u["particle_mass"] = p.cell_size, p.particle_mass
    u["cell_reach"] = p.cells_per_h
    u["air_drag"] = p.air_drag
    u["grid_dims"], u["num_cells"] = p.grid_dims, p.num_cells
    u["gravity"], u["wind"] = p.gravity, p.wind
    u["rest_density"], u["stiffness"] = p.rest_density, p.stiffness
    u["viscosity"] = p.viscosity
    u["buoyancy"], u["restitution"] = p.buoyancy, p.restitution
    u["h"], u["h2"] = h, h * h
    for name, value in kernel_constants(h).items():
        u[name] = value
    u["capacity"] = capacity
    u["emitter_center"], u["emitter_radius"] = p.emitter_position, p.emitter_radius
    u["emitter_velocity"], u["emit_jitter"] = p.emit_velocity, p.emit_jitter
    u["emitter_u"], u["emitter_v"] = eu, ev
    u["lifetime"], u["lifetime_jitter"] = p.lifetime, p.lifetime_jitter
    u["seed"] = p.seed & 0xFFFFFFFF
    u["emit_layer_points"] = layer_points
    u["emit_spacing"] = p.lattice_spacing
    u["emit_temperature"] = p.emit_temperature
    u["emit_cos_spread"] = math.cos(math.radians(p.emit_spread))
    u["thermal_expansion"] = p.thermal_expansion
    u["turbulence"] = p.turbulence
    u["noise_frequency"] = 1.0 / p.turbulence_scale
    u["cooling"], u["dissipation"] = p.cooling, p.dissipation
    return u


def step_block(base: np.ndarray, p: SimParams, time: float, dt: float,
               emission: EmissionStep) -> np.ndarray:
    """``base`` (from :func:`parameter_block`) with one step's fields: dt (s), what the step
    emits, and the air of the step starting at ``time`` (s): its wind and gust (taken at the
    step's middle), its turbulence's two fields, its cooling and dissipation factors."""
    u = base.copy()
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
