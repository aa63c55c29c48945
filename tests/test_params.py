"""SimParams and Simulation reject bad input with a ValueError naming field, value and range."""

import math

import numpy as np
import pytest

from pywgsmoke import SimParams, Simulation
from pywgsmoke.sim.layout import PARTICLE_DTYPE


def test_report_model_has_the_reports_values():
    p = SimParams.report_model()
    assert (p.rest_density, p.particle_mass, p.smoothing_radius) == (0.59, 5e-5, 0.06)
    assert (p.stiffness, p.viscosity, p.buoyancy, p.dt) == (4.0, 0.01, 5.0, 0.005)
    assert p.gravity == (0.0, -9.81, 0.0)
    assert (p.domain_min, p.domain_max, p.walls) == ((-0.6, 0.0, -0.6), (0.6, 1.5, 0.6), "box")
    # Every extension off.
    assert (p.air_drag, p.emit_temperature, p.cooling, p.turbulence, p.gust, p.dissipation) == (
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert p.emit_pattern == "lattice" and p.wind_velocity == (0.0, 0.0, 0.0)
    assert SimParams.report_model(max_particles=20000).max_particles == 20000
    # The defaults keep the report's SPH parameters but its viscosity (a fifth of it: the
    # smoke's eddies spread it instead of it moving as one, docs/physics.md) and its heat
    # mixing off.
    d = SimParams()
    assert (d.rest_density, d.particle_mass, d.smoothing_radius, d.stiffness) == (
        p.rest_density, p.particle_mass, p.smoothing_radius, p.stiffness)
    assert d.viscosity == p.viscosity / 5 and p.heat_mixing == 0.0 < d.heat_mixing
    # About 11-12 particles inside the support at rest spacing.
    inside = 4 / 3 * math.pi * p.smoothing_radius**3 / p.rest_spacing**3
    assert 10 < inside < 14


BAD = [
    ("smoothing_radius", 0.0, "smoothing_radius=0.0"),
    ("smoothing_radius", -0.06, "smoothing_radius=-0.06"),
    ("particle_mass", 0.0, "particle_mass"),
    ("rest_density", -1.0, "rest_density"),
    ("stiffness", 0.0, "stiffness"),
    ("max_particles", 0, "max_particles=0"),
    ("max_particles", 2.5, "max_particles=2.5"),
    ("viscosity", -0.01, "viscosity=-0.01"),
    ("buoyancy", math.nan, "buoyancy=nan"),
    ("dt", 0.0, "dt=0.0"),
    ("dt", 1.0, "dt=1.0"),
    ("restitution", 1.5, "restitution=1.5"),
    ("gravity", (0.0, math.inf, 0.0), r"gravity\[1\]=inf"),
    ("gravity", (0.0, 1.0), "gravity"),
    ("wind", "abc", "wind"),
    ("emit_rate", -5.0, "emit_rate=-5.0"),
    ("emit_jitter", 2.0, "emit_jitter=2.0"),
    ("lifetime", 0.0, "lifetime=0.0"),
    ("lifetime_jitter", 50.0, "lifetime_jitter=50.0"),
    ("emitter_radius", 0.0, "emitter_radius=0.0"),
    ("emit_velocity", (0.0, 0.0, 0.0), "emit_velocity"),
    ("emitter_position", (5.0, 0.1, 0.0), "emitter_position"),
    ("spheres", (((0.0, 0.5, 0.0), 0.0),), r"spheres\[0\].radius=0.0"),
    ("spheres", (((0.0, math.nan, 0.0), 0.1),), r"spheres\[0\].center\[1\]=nan"),
    ("spheres", ((1, 2, 3),), r"spheres\[0\]"),
    ("seed", -1, "seed=-1"),
    ("air_drag", -1.0, "air_drag=-1.0"),
    ("cells_per_h", 0, "cells_per_h=0"),
    ("grid_sort", "quick", "grid_sort=.quick."),
    ("domain_min", (4.5, 0.0, 0.0), "domain_min"),
]


@pytest.mark.parametrize("field,value,match", BAD, ids=[f"{b[0]}={b[1]}" for b in BAD])
def test_bad_field_is_named(field, value, match):
    with pytest.raises(ValueError, match=match):
        SimParams(**{field: value})


def test_domain_min_not_below_max():
    with pytest.raises(ValueError, match="min must be < max.*y"):
        SimParams(domain_min=(-1, 2, -1), domain_max=(1, 1, 1), emit_rate=0.0)


def test_release_region_too_wide_for_the_grid():
    # Cell coordinates stay far inside i32 (and the fitted grid's spans inside f32's exact
    # integers): the region where particles live spans at most MAX_SPAN_CELLS finest cells.
    with pytest.raises(ValueError, match="smoothing_radius=0.001: the release region is 2008 m"):
        SimParams(smoothing_radius=0.001, release_distance=1000.0, emit_rate=0.0)
    SimParams(smoothing_radius=0.001, release_distance=100.0, emit_rate=0.0)


def test_more_particles_than_the_device_allows(device):
    limit = device.limits["max-storage-buffer-binding-size"]
    too_many = limit // PARTICLE_DTYPE.itemsize + 1
    with pytest.raises(ValueError, match=f"max_particles={too_many}"):
        Simulation(SimParams(max_particles=too_many), device=device)


@pytest.fixture(scope="module")
def small_sim(device):
    return Simulation(SimParams(max_particles=8, emit_rate=0.0), device=device)


@pytest.mark.parametrize(
    "args,match",
    [
        ((np.zeros((3, 2)), np.zeros((3, 3)), np.ones(3)), r"position: shape \(3, 2\)"),
        ((np.zeros((3, 3)), np.zeros((2, 3)), np.ones(3)), r"velocity: shape \(2, 3\)"),
        ((np.zeros((3, 3)), np.zeros((3, 3)), np.ones(4)), r"lifetime: shape \(4,\)"),
        ((np.zeros((9, 3)), np.zeros((9, 3)), np.ones(9)), "9 particles, max_particles is 8"),
        ((np.full((1, 3), np.nan), np.zeros((1, 3)), np.ones(1)), "position: contains NaN"),
        ((np.zeros((2, 3)), np.zeros((2, 3)), np.array([1.0, 0.0])), "lifetime contains 0.0"),
    ],
)
def test_set_particles_rejects(small_sim, args, match):
    with pytest.raises(ValueError, match=match):
        small_sim.set_particles(*args)


@pytest.mark.parametrize("dt", [0.0, -0.01, math.nan, 1.0, "0.01"])
def test_step_rejects_bad_dt(small_sim, dt):
    with pytest.raises(ValueError, match="dt="):
        small_sim.step(dt)


def test_unknown_stage(small_sim):
    with pytest.raises(ValueError, match="unknown stage"):
        small_sim.run_stages(["simulate_everything"])
