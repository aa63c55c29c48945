"""Emission (the seed's stage 1): count, placement, determinism and a full pool, for the seed's
lattice layers and for the continuous stream."""

import math

import numpy as np

from pywgsmoke import SimParams, Simulation
from pywgsmoke.sim.emitter import EmissionClock, disc_basis, disc_lattice


def emitter_params(**kw):
    base = dict(max_particles=2048, spheres=(), emitter_position=(0.0, 0.3, 0.0),
                emitter_radius=0.1, emit_velocity=(0.0, 0.5, 0.0), emit_jitter=0.1,
                lifetime=5.0, lifetime_jitter=1.0, seed=3)
    base.update(kw)
    return SimParams.seed_model(**base)


def test_disc_lattice_spacing_and_extent():
    pts = disc_lattice(0.1, 0.04)
    assert len(pts) == 21  # 0, +-1, +-2 in each axis inside r = 0.1 (2.5 spacings)
    assert (np.linalg.norm(pts, axis=1) <= 0.1 + 1e-7).all()
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1) + np.eye(len(pts))
    np.testing.assert_allclose(d.min(), 0.04, rtol=1e-6)
    assert len(disc_lattice(0.01, 0.04)) == 1  # always the centre


def test_emission_clock_counts_whole_layers():
    clock = EmissionClock(rate=100.0, points_per_layer=10, capacity=10_000)
    counts = [clock.advance(0.005).count for _ in range(400)]  # 2 s
    assert all(c % 10 == 0 for c in counts)
    assert sum(counts) == 200 + 10  # 100/s for 2 s, plus the first layer at t = 0
    assert EmissionClock(0.0, 10, 100).advance(1.0).count == 0


def test_rest_emit_rate_puts_layers_one_spacing_apart():
    p = emitter_params()
    rate = p.rest_emit_rate()
    points = len(disc_lattice(p.emitter_radius, p.lattice_spacing))
    interval = points / rate
    np.testing.assert_allclose(0.5 * interval, p.lattice_spacing, rtol=1e-12)


def test_emitted_particles_placement(device):
    p = emitter_params()
    p = p.replace(emit_rate=p.rest_emit_rate())  # layers one lattice spacing apart
    dt = 0.1
    sim = Simulation(p, device=device)
    sim.run_stages(["emit_particle"], dt=dt)
    s = sim.read_particles()
    points = len(disc_lattice(p.emitter_radius, p.lattice_spacing))
    layers = len(s) // points
    assert len(s) == layers * points and layers >= 2
    # The first slots are handed out first.
    np.testing.assert_array_equal(np.sort(s.index), np.arange(len(s)))
    axis, u, v = disc_basis(p.emit_velocity)
    rel = s.position - np.asarray(p.emitter_position)
    along = rel @ axis
    radial = np.linalg.norm(rel - along[:, None] * axis, axis=1)
    jitter = p.emit_jitter * p.lattice_spacing
    assert (radial <= p.emitter_radius + math.sqrt(2) * jitter + 1e-6).all()
    assert (along >= -jitter - 1e-6).all()
    assert along.max() <= 0.5 * dt + jitter  # travelled at most v dt
    # Particle k (slot k) is lattice point k % points of layer k // points, which has
    # travelled emit_velocity * age; only the jitter separates it from that spot.
    step = EmissionClock(p.emit_rate, points, p.max_particles).advance(dt)
    order = np.argsort(s.index)
    k = np.arange(len(s))
    lattice = disc_lattice(p.emitter_radius, p.lattice_spacing).astype(np.float64)
    age = step.age0 - (k // points) * step.interval
    expected = (np.asarray(p.emitter_position) + lattice[k % points, :1] * u
                + lattice[k % points, 1:] * v + age[:, None] * np.asarray(p.emit_velocity))
    offset = np.abs(s.position[order] - expected)
    assert (offset <= jitter + 1e-6).all()
    assert offset.max() > 0.3 * jitter  # the jitter is really there
    np.testing.assert_allclose(s.velocity, np.tile(p.emit_velocity, (len(s), 1)))
    assert (np.abs(s.lifetime - p.lifetime) <= p.lifetime_jitter + 1e-6).all()
    assert s.lifetime.std() > 0.1 * p.lifetime_jitter  # jittered, not constant
    # At the rest rate, lattice and layers keep particles about one spacing apart.
    d = np.linalg.norm(s.position[:, None] - s.position[None], axis=-1) + np.eye(len(s))
    assert d.min() > p.lattice_spacing * (1 - 2 * math.sqrt(3) * p.emit_jitter) - 1e-6


def test_emission_is_deterministic_for_a_seed(device):
    def emitted(seed):
        sim = Simulation(emitter_params(emit_rate=500.0, seed=seed), device=device)
        for _ in range(5):
            sim.run_stages(["emit_particle"], dt=0.01)
        s = sim.read_particles()
        return s.position[np.argsort(s.index)], s.lifetime[np.argsort(s.index)]

    a, la = emitted(3)
    b, lb = emitted(3)
    c, _ = emitted(4)
    assert len(a) > 0
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(la, lb)
    assert a.shape == c.shape and not np.array_equal(a, c)


def test_exhausted_deadlist_stops_and_resumes_emission(device):
    p = emitter_params(max_particles=60, emit_rate=4000.0, lifetime=0.05, lifetime_jitter=0.0)
    sim = Simulation(p, device=device)
    seen_full = False
    emitted_before = None
    for _ in range(40):
        sim.step(dt=0.005)
        c = sim.read_counters()
        assert c["dead"] <= sim.capacity  # no wrap-around below zero
        alive = len(sim.read_particles())
        assert alive + int(c["dead"]) == sim.capacity
        if c["dead"] == 0 and not seen_full:
            seen_full = True
            emitted_before = int(c["emitted"])
    assert seen_full, "the pool never filled up"
    # Particles live 10 steps; after they died emission went on.
    assert int(sim.read_counters()["emitted"]) > emitted_before
    assert int(sim.read_counters()["killed"]) > 0
