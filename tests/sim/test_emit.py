"""Emission (the report's stage 1): count, placement, determinism and a full pool, for the report's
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
    return SimParams.report_model(**base)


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


# ---------------------------------------------------------------------------------------------
# The continuous stream


def stream_params(**kw):
    return emitter_params(**{"emit_pattern": "stream", "emit_spread": 12.0,
                             "emit_temperature": 80.0, "cooling": 0.5, "dissipation": 0.3,
                             **kw})


def test_stream_carries_fractions():
    from pywgsmoke.sim.emitter import StreamEmission
    from pywgsmoke.sim.params import Emitter

    clock = StreamEmission([Emitter(rate=333.0)], capacity=100_000)
    counts = [clock.advance(0.005, 0.005 * i).count for i in range(600)]  # 3 s
    assert sum(counts) == int(333.0 * 3.0 + 1e-9)
    assert set(counts) <= {1, 2}  # 1.665 a step: one or two, never a layer's worth


def test_stream_emission_placement(device):
    p = stream_params(emit_rate=20_000.0)
    dt = 0.05
    sim = Simulation(p, device=device)
    sim.run_stages(["emit_particle"], dt=dt)
    s = sim.read_particles()
    assert len(s) == 1000
    axis, u, v = disc_basis(p.emit_velocity)
    speed = np.linalg.norm(p.emit_velocity)
    # Every velocity has the emitter's speed, inside the cone, the cone's whole width used.
    np.testing.assert_allclose(np.linalg.norm(s.velocity, axis=1), speed, rtol=1e-5)
    tilt = np.degrees(np.arccos(np.clip(s.velocity @ axis / speed, -1, 1)))
    assert tilt.max() <= 12.0 + 1e-3 and np.percentile(tilt, 90) > 9.0
    # Each particle left a point of the disc `age` before the step's end, age in [0, dt).
    assert (s.age >= 0).all() and (s.age < dt).all()
    start = s.position - s.velocity * s.age[:, None] - np.asarray(p.emitter_position)
    np.testing.assert_allclose(start @ axis, 0.0, atol=1e-5)
    radial = np.linalg.norm(start - (start @ axis)[:, None] * axis, axis=1)
    assert radial.max() <= p.emitter_radius * (1 + 1e-5)
    # Uniform by area: half of them within R / sqrt(2); uniform in time: no layers.
    assert 0.44 < np.mean(radial < p.emitter_radius / math.sqrt(2)) < 0.56
    ages, _ = np.histogram(s.age, bins=10, range=(0, dt))
    assert ages.min() > 0.6 * ages.mean()
    # Hot and cooled, thinned for their age since emission.
    np.testing.assert_allclose(s.temperature, 80.0 * np.exp(-0.5 * s.age), rtol=1e-5)
    np.testing.assert_allclose(s.smoke, np.exp(-0.3 * s.age), rtol=1e-5)


def test_stream_emission_is_deterministic_and_at_the_rate(device):
    def emitted(seed):
        p = stream_params(emit_rate=900.0, seed=seed)
        sim = Simulation(p, device=device)
        for _ in range(40):
            sim.run_stages(["emit_particle"], dt=0.005)
        s = sim.read_particles()
        order = np.argsort(s.index)
        return s.position[order], s.velocity[order]

    a, va = emitted(3)
    b, vb = emitted(3)
    c, _ = emitted(4)
    assert len(a) == int(900 * 0.2 + 1e-9)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(va, vb)
    assert not np.array_equal(a, c)


def test_stream_rest_rate_is_rest_number_density():
    p = stream_params()
    area = math.pi * p.emitter_radius**2
    np.testing.assert_allclose(p.rest_emit_rate(),
                               p.rest_density / p.particle_mass * area * 0.5, rtol=1e-12)
