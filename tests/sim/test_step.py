"""Whole steps: repeatable run to run, the same timed or not, the pool's invariants over
thousands of steps, and the default scene stable."""

import numpy as np
import pytest
from test_emit import emitter_params

from pywgsmoke import SimParams, Simulation, gpu


@pytest.mark.slow
def test_full_steps_are_repeatable(device):
    # Particles die and their slots are reused all the time here. Released slots return to
    # DeadList in slot order and each grid cell is ordered by slot, so the order the GPU ran
    # its atomics in does not matter: two runs agree exactly.
    def run():
        p = emitter_params(emit_rate=900.0, lifetime=0.3, lifetime_jitter=0.1,
                           max_particles=600, walls="open-top", release_distance=0.0)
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
                       walls="open-top", release_distance=0.0)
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


@pytest.mark.parametrize("walls", ["box", "open-top", "floor-back"])
@pytest.mark.slow
def test_invariants_over_1000_steps(device, walls):
    p = emitter_params(
        max_particles=1500, emit_rate=900.0, lifetime=1.2, lifetime_jitter=0.4,
        walls=walls, spheres=(((0.0, 0.8, 0.0), 0.15), ((0.3, 1.2, 0.2), 0.1)),
        wind=(0.2, 0.0, 0.1),
    )
    sim = Simulation(p, device=device)
    lo, hi = np.asarray(p.release_min), np.asarray(p.release_max)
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


@pytest.mark.slow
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


@pytest.mark.slow
def test_neighbour_list_and_grid_search_agree_over_the_default_scene(device):
    # 400 steps of the default scene (emission, deaths, lone particles and crowded cells
    # under the lid): the force pass over the density pass's list and the force pass's own
    # grid search give the same particles, to the bit.
    def run(listed):
        sim = Simulation(SimParams(neighbour_list=listed, sph_path="lanes"), device=device)
        assert sim.sph.neighbour_list is listed
        for _ in range(400):
            sim.step()
        s = sim.read_particles()
        order = np.argsort(s.index)
        return s.position[order], s.velocity[order], s.force[order], s.density[order]

    listed, searched = run(True), run(False)
    assert len(listed[0]) > 300
    for x, y in zip(listed, searched):
        np.testing.assert_array_equal(x, y)


@pytest.mark.slow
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
