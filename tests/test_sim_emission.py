"""Emission (count, placement, determinism, exhaustion) and the pool's invariants over time."""

import math

import numpy as np
import pytest

from pywgsmoke import SimParams, Simulation, gpu
from pywgsmoke.sim.emitter import EmissionClock, disc_basis, disc_lattice


def emitter_params(**kw):
    base = dict(max_particles=2048, spheres=(), emitter_position=(0.0, 0.3, 0.0),
                emitter_radius=0.1, emit_velocity=(0.0, 0.5, 0.0), emit_jitter=0.1,
                lifetime=5.0, lifetime_jitter=1.0, seed=3)
    base.update(kw)
    return SimParams(**base)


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


def test_full_steps_are_repeatable(device):
    # Particles die and their slots are reused all the time here. Released slots return to
    # DeadList in slot order and each grid cell is ordered by slot, so the order the GPU ran
    # its atomics in does not matter: two runs agree exactly.
    def run():
        p = emitter_params(emit_rate=900.0, lifetime=0.3, lifetime_jitter=0.1,
                           max_particles=600, open_top=True)
        sim = Simulation(p, device=device)
        for _ in range(300):
            sim.step()
        s = sim.read_particles()
        dead = sim.read_buffer("dead_list", np.uint32, sim.dead_count)
        return s.index, s.position, s.velocity, dead, int(sim.read_counters()["killed"])

    a, b = run(), run()
    assert a[4] > 500  # slots were reused many times over
    for x, y in zip(a[:4], b[:4]):
        np.testing.assert_array_equal(x, y)


def test_timed_steps_give_the_untimed_particles(device):
    # Untimed, a step's dispatches share compute passes (gpu.PassRecorder); under a PassTimer
    # each has its own. Both must run the same work in the same order, deaths, reuse and
    # emission included.
    p = emitter_params(emit_rate=900.0, lifetime=0.3, lifetime_jitter=0.1, max_particles=600,
                       open_top=True)
    sims = [Simulation(p, device=device) for _ in range(2)]
    timer = gpu.PassTimer(device, max_passes=64)
    for _ in range(120):
        sims[0].step()
        timer.begin()
        sims[1].step(timer=timer)
    assert len(timer.read()) > 5  # the timed step really had a pass per dispatch
    a, b = (s.read_particles() for s in sims)
    assert len(a) > 100 and int(sims[0].read_counters()["killed"]) > 100
    for field in ("index", "position", "velocity", "density", "force", "lifetime"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    np.testing.assert_array_equal(*(s.read_buffer("dead_list", np.uint32) for s in sims))


def test_neighbour_list_and_grid_search_agree_over_the_default_scene(device):
    # 400 steps of the default scene (emission, deaths, lone particles and crowded cells
    # under the lid): the force pass over the density pass's list and the force pass's own
    # grid search give the same particles, to the bit.
    def run(listed):
        sim = Simulation(SimParams(neighbour_list=listed), device=device)
        assert sim.neighbour_list is listed
        for _ in range(400):
            sim.step()
        s = sim.read_particles()
        order = np.argsort(s.index)
        return s.position[order], s.velocity[order], s.force[order], s.density[order]

    listed, searched = run(True), run(False)
    assert len(listed[0]) > 300
    for x, y in zip(listed, searched):
        np.testing.assert_array_equal(x, y)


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


@pytest.mark.parametrize("open_top", [False, True], ids=["closed", "open"])
def test_invariants_over_1000_steps(device, open_top):
    p = emitter_params(
        max_particles=1500, emit_rate=900.0, lifetime=1.2, lifetime_jitter=0.4,
        open_top=open_top, spheres=(((0.0, 0.8, 0.0), 0.15), ((0.3, 1.2, 0.2), 0.1)),
        wind=(0.2, 0.0, 0.1),
    )
    sim = Simulation(p, device=device)
    lo, hi = np.asarray(p.domain_min), np.asarray(p.domain_max)
    for step in range(1, 1001):
        sim.step()
        if step % 100:
            continue
        s = sim.read_particles()
        c = sim.read_counters()
        dead = sim.read_buffer("dead_list", np.uint32, int(c["dead"]))
        assert len(s) + int(c["dead"]) == sim.capacity, step
        assert len(np.unique(dead)) == len(dead), "a slot is twice in DeadList"
        assert not np.intersect1d(dead, s.index).size, "a slot is alive and in DeadList"
        for name in ("position", "velocity", "force", "density", "pressure", "lifetime"):
            assert np.isfinite(getattr(s, name)).all(), (step, name)
        assert (s.position >= lo).all() and (s.position < hi).all(), step
        for center, radius in p.spheres:
            assert (np.linalg.norm(s.position - center, axis=1) >= radius * (1 - 1e-4)).all()
    assert int(sim.read_counters()["killed"]) > 1000  # the pool really cycled


def test_passes_over_the_pool_cover_the_slots_in_use(device):
    # A pool much bigger than the smoke: the grid build and the return to DeadList run over
    # [0, Counters.high_water) only. Every living particle must still be in the grid, every
    # release still returned, through emission, deaths, reuse and a reset.
    p = emitter_params(max_particles=20000, emit_rate=900.0, lifetime=0.6, lifetime_jitter=0.2)
    sim = Simulation(p, device=device)
    highs = []
    for step in range(1, 401):
        sim.step()
        if step % 50:
            continue
        # The grid counted again (a divide alone changes nothing here): every living
        # particle is in it.
        sim.run_stages(["grid_particle_divide", "sort_grid"])
        s = sim.read_particles()
        c = sim.read_counters()
        high = int(c["high_water"])
        highs.append(high)
        assert len(s) + int(c["dead"]) == sim.capacity, step
        assert len(s) == 0 or s.index.max() < high <= sim.capacity, step
        assert int(c["grid"]) == len(s), step
    c = sim.read_counters()
    assert int(c["killed"]) > 500 and highs[-1] < sim.capacity // 4  # reuse, not fresh slots
    assert highs == sorted(highs)
    # After set_particles the mark restarts at the new count.
    pos = np.zeros((10, 3), np.float32) + np.linspace(0.1, 0.3, 10)[:, None].astype(np.float32)
    sim.set_particles(pos, np.zeros_like(pos), np.ones(10, np.float32))
    assert int(sim.read_counters()["high_water"]) == 10
    sim.run_stages(["grid_particle_divide", "sort_grid"])
    assert int(sim.read_counters()["grid"]) == 10


def test_default_scene_stable_at_dt_0_01(device):
    sim = Simulation(SimParams(max_particles=4000), device=device)
    start_y = sim.params.emitter_position[1]
    for _ in range(300):  # 3 s of simulated time
        sim.step(dt=0.01)
    s = sim.read_particles()
    assert len(s) > 600
    assert np.isfinite(s.position).all() and np.isfinite(s.velocity).all()
    speed = np.linalg.norm(s.velocity, axis=1)
    # Stable: no particle flung apart (the buoyant terminal speeds here stay under ~9 m/s).
    assert speed.max() < 15.0, speed.max()
    assert s.density.max() < 4 * sim.params.rest_density
    assert s.position[:, 1].mean() > start_y + 0.5  # the smoke rose
