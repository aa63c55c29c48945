"""Several emitters in one emission dispatch: shapes, rates, bursts, motion, materials and
temperatures per emitter; a full pool cuts a burst and counts what it dropped; spheres the
application moves push the smoke; a fan blows it."""

import math

import numpy as np
import pytest
from simcase import by_slot, make

from pywgsmoke import SimParams
from pywgsmoke.sim.params import MATERIALS, Emitter


def quiet(**kw):
    """The report's physics without its buoyancy: particles move only as emitted."""
    return dict(buoyancy=0.0, **kw)


def test_emitters_of_every_shape_in_one_step(device):
    emitters = (
        Emitter(shape="disc", position=(-0.3, 0.3, 0.0), radius=0.1, velocity=(0, 0.5, 0),
                rate=4000.0, temperature=50.0, material="steam"),
        Emitter(shape="sphere", position=(0.2, 0.8, 0.1), radius=0.15, velocity=(0, 0, 0),
                outward=0.4, spread=0.0, rate=6000.0, material="soot", lifetime=3.0,
                lifetime_jitter=0.0),
        Emitter(shape="box", position=(0.0, 1.2, -0.3), size=(0.2, 0.05, 0.1),
                velocity=(0.3, 0, 0), rate=2000.0, temperature=-20.0, material="fire"),
    )
    sim = make(device, max_particles=4096, emitters=emitters, **quiet())
    dt = 0.05
    sim.run_stages(["emit_particle"], dt=dt)
    s = by_slot(sim.read_particles())
    assert len(s["index"]) == 200 + 300 + 100
    for e in emitters:
        mine = s["material"] == MATERIALS.index(e.material)
        assert mine.sum() == int(e.rate * dt)
        start = s["position"][mine] - s["velocity"][mine] * s["age"][mine, None]
        rel = start - np.asarray(e.position)
        if e.shape == "disc":
            assert np.abs(rel[:, 1]).max() < 1e-5 and np.linalg.norm(rel, axis=1).max() <= 0.1
        elif e.shape == "sphere":
            r = np.linalg.norm(rel, axis=1)
            assert r.max() <= 0.15 + 1e-5 and 0.44 < np.mean(r < 0.15 / 2 ** (1 / 3)) < 0.56
            # Outward: each velocity points away from the centre, at 0.4 m/s.
            np.testing.assert_allclose((s["velocity"][mine] * rel).sum(1) / r, 0.4, rtol=1e-4)
            np.testing.assert_allclose(s["lifetime"][mine], 3.0)
        else:
            assert (np.abs(rel) <= np.asarray(e.size) + 1e-5).all()
            assert (np.abs(rel) > 0.8 * np.asarray(e.size)).any(axis=0).all()  # fills the box
        np.testing.assert_allclose(s["temperature"][mine], e.temperature, rtol=1e-6)


def test_a_burst_larger_than_the_pool_is_cut_and_counted(device):
    burst = Emitter(shape="sphere", position=(0.0, 0.7, 0.0), radius=0.1, velocity=(0, 0, 0),
                    outward=1.0, bursts=((0.02, 3000),), lifetime=5.0, material="soot")
    steady = Emitter(position=(0.3, 0.2, 0.3), radius=0.05, rate=400.0)
    sim = make(device, max_particles=1000, emitters=(steady, burst), **quiet())
    for _ in range(10):
        sim.step(dt=0.005)
        c = sim.read_counters()
        assert c["dead"] <= sim.capacity  # never below zero
    c = sim.read_counters()
    assert c["dead"] == 0 and c["emitted"] == 1000
    assert c["dropped"] == 3000 + 20 - 1000  # the burst's step wanted more than was free
    alive = by_slot(sim.read_particles())
    # The steady emitter comes first: its 2 a step up to the burst's went in, the burst got
    # the rest of the free slots, and nothing after.
    assert (alive["material"] == 0).sum() == 10
    assert (alive["material"] == MATERIALS.index("soot")).sum() == 990


def test_a_moving_emitter_leaves_a_trail(device):
    path = ((0.0, -0.4, 0.5, 0.0), (1.0, 0.4, 0.5, 0.0))
    trail = Emitter(position=(-0.4, 0.5, 0.0), radius=0.005, velocity=(0, 0.01, 0),
                    spread=0.0, rate=500.0, path=path)
    sim = make(device, max_particles=2048, emitters=(trail,), viscosity=0.0,
               **quiet(stiffness=1e-3))
    sim.advance(1.0)
    s = by_slot(sim.read_particles())
    # Emitted at time 1 - age, each started where the path was then.
    emitted_at = sim.time - s["age"]
    expected_x = np.interp(emitted_at, [0.0, 1.0], [-0.4, 0.4])
    # (The line's own pressure spreads its ends a little.)
    np.testing.assert_allclose(s["position"][:, 0], expected_x, atol=0.05)
    assert np.ptp(s["position"][:, 0]) > 0.7


def test_orbit_moves_the_centre():
    e = Emitter(position=(0.0, 0.5, 0.0), orbit_radius=0.3, orbit_period=2.0)
    np.testing.assert_allclose(e.center_at(0.0), (0.3, 0.5, 0.0))
    np.testing.assert_allclose(e.center_at(0.5), (0.0, 0.5, 0.3), atol=1e-12)
    with pytest.raises(ValueError, match="a path or an orbit"):
        Emitter(orbit_radius=0.3, path=((0, 0, 0, 0), (1, 1, 1, 1)))


@pytest.mark.parametrize("bad, match", [
    (dict(shape="cone"), "shape='cone'"), (dict(material="gold"), "material='gold'"),
    (dict(bursts=((1.0, 0),)), r"bursts\[0\].count"),
    (dict(path=((1.0, 0, 0, 0), (0.5, 0, 0, 0))), "must increase"),
    (dict(temperature=-500.0), "temperature"), (dict(spread=200.0), "spread"),
])
def test_bad_emitters_are_named(bad, match):
    with pytest.raises(ValueError, match=match):
        Emitter(**bad)


def test_emitters_outside_the_domain_and_too_many_are_refused():
    with pytest.raises(ValueError, match=r"emitters\[0\].position"):
        SimParams(emitters=(Emitter(position=(5.0, 0.5, 0.0)),))
    with pytest.raises(ValueError, match="at most 16"):
        SimParams(emitters=(Emitter(),) * 17)


def test_a_dragged_sphere_pushes_the_smoke(device):
    # Still smoke on a lattice at rest spacing (below rest density: no pressure, at rest); a
    # sphere dragged into it at 1 m/s for 0.25 s.
    sphere = ((-0.25, 0.7, 0.0), 0.12)
    sim = make(device, max_particles=8192, spheres=(sphere,), **quiet(air_drag=2.0))
    spacing = sim.params.rest_spacing
    ticks = [np.arange(a, b, spacing) for a, b in ((-0.2, 0.4), (0.5, 0.9), (-0.2, 0.2))]
    pos = np.stack(np.meshgrid(*ticks, indexing="ij"), -1).reshape(-1, 3).astype(np.float32)
    pos = pos[np.linalg.norm(pos - sphere[0], axis=1) > sphere[1]]
    n = len(pos)
    sim.set_particles(pos, np.zeros_like(pos), np.full(n, 10.0, np.float32))
    dt = 0.005
    center = np.array(sphere[0])
    for _ in range(50):
        center = center + np.array([1.0, 0.0, 0.0]) * dt
        sim.move_sphere(0, center, (1.0, 0.0, 0.0))
        sim.step(dt=dt)
    s = by_slot(sim.read_particles())
    offset = s["position"] - center
    r = np.linalg.norm(offset, axis=1)
    assert (r >= sphere[1] * (1 - 1e-4)).all()  # none inside the sphere after the step
    np.testing.assert_allclose(sim.spheres[0][0], center, atol=1e-6)
    # Just ahead of the sphere the smoke moves with it; far from it the smoke is still.
    ahead = (offset[:, 0] > 0.5 * r) & (r < sphere[1] + 0.04)
    pushed = s["velocity"][ahead, 0]
    assert ahead.sum() > 20 and (pushed > 0.1).mean() > 0.9 and pushed.mean() > 0.3
    far = r > 0.35
    assert far.sum() > 100 and np.abs(s["velocity"][far]).max() < 0.05


def test_move_sphere_checks_its_input(device):
    sim = make(device, spheres=(((0.0, 0.7, 0.0), 0.1),))
    with pytest.raises(ValueError, match="index=1"):
        sim.move_sphere(1, (0, 0, 0))
    with pytest.raises(ValueError, match="center"):
        sim.move_sphere(0, (0, math.nan, 0))


def test_a_fan_blows_the_smoke_along_its_jet(device):
    sim = make(device, max_particles=64, air_drag=4.0, **quiet())
    pos = np.array([[-0.3, 0.7, 0.0], [-0.3, 0.7, 0.4], [0.55, 0.7, 0.0]], np.float32)
    sim.set_particles(pos, np.zeros_like(pos), np.full(3, 10.0, np.float32))
    sim.set_fan((-0.5, 0.7, 0.0), (2.0, 0.0, 0.0), radius=0.1, length=1.5)
    sim.step(dt=0.005)
    v = by_slot(sim.read_particles())["velocity"]
    # On the axis, inside its reach: dt drag times the jet's speed; off the axis almost none.
    np.testing.assert_allclose(v[0], [0.005 * 4.0 * 2.0, 0.0, 0.0], rtol=1e-3, atol=1e-7)
    assert abs(v[1, 0]) < 1e-3 * v[0, 0] and 0 < v[2, 0] < v[0, 0]
    sim.set_fan()
    sim.step(dt=0.005)
    v2 = by_slot(sim.read_particles())["velocity"]
    assert v2[0, 0] < v[0, 0]  # no fan, still air: drag slows it


def test_a_sphere_on_a_path_follows_it_and_pushes_the_smoke(device):
    from pywgsmoke.sim.params import path_point

    path = ((0.0, -0.4, 0.7, 0.0), (1.0, 0.4, 0.7, 0.0))
    sphere = ((-0.4, 0.7, 0.0), 0.12)
    sim = make(device, max_particles=4096, spheres=(sphere,), sphere_paths=(path,),
               **quiet(air_drag=2.0))
    rng = np.random.default_rng(3)
    pos = rng.uniform([-0.3, 0.55, -0.15], [0.5, 0.85, 0.15], (1500, 3)).astype(np.float32)
    pos = pos[np.linalg.norm(pos - sphere[0], axis=1) > sphere[1]]
    sim.set_particles(pos, np.zeros_like(pos), np.full(len(pos), 10.0, np.float32))
    sim.advance(0.5)
    center, radius = sim.spheres[0]
    np.testing.assert_allclose(center, path_point(path, sim.time), atol=1e-9)
    s = by_slot(sim.read_particles())
    r = np.linalg.norm(s["position"] - center, axis=1)
    assert (r >= radius * (1 - 1e-4)).all()
    ahead = (r < radius + 0.04) & (s["position"][:, 0] > center[0] + 0.05)
    assert ahead.sum() > 10 and s["velocity"][ahead, 0].mean() > 0.2


def lobe_field(directions, seed):
    """emit.wgsl's lobe_field in float64: the bumps around the directions hashed from seed."""
    from pywgsmoke.sim.air import pcg
    from pywgsmoke.sim.emitter import LOBE_COUNT, LOBE_SHARPNESS

    def unit(h):
        return float(int(h) >> 8) / 16777216.0

    total = np.zeros(len(directions))
    for i in range(LOBE_COUNT):
        h0 = pcg((seed + i) & 0xFFFFFFFF)
        h1 = pcg(h0)
        h2 = pcg(h1)
        a = np.array([unit(h0), unit(h1), unit(h2)]) * 2.0 - 1.0
        a /= np.linalg.norm(a)
        total += (-1.0 if i & 1 else 1.0) * np.exp(LOBE_SHARPNESS * (directions @ a - 1.0))
    return total


def test_a_burst_with_lobes_varies_its_speed_and_heat_by_direction(device):
    from pywgsmoke.sim.emitter import lobe_seed

    lobes = 0.6
    burst = Emitter(shape="sphere", position=(0.0, 1.0, 0.0), radius=0.2, velocity=(0, 0, 0),
                    outward=2.0, spread=0.0, bursts=((0.0, 3000),), temperature=300.0,
                    lobes=lobes, material="fire", lifetime=5.0, lifetime_jitter=0.0)
    sim = make(device, max_particles=4096, emitters=(burst,), cooling=0.0, seed=3, **quiet())
    sim.run_stages(["emit_particle"], dt=0.005)
    s = by_slot(sim.read_particles())
    assert len(s["index"]) == 3000
    v = s["velocity"].astype(np.float64)
    speed = np.linalg.norm(v, axis=1)
    d = v / speed[:, None]
    factor = np.maximum(1.0 + lobes * lobe_field(d, lobe_seed(3, burst.position)), 0.1)
    np.testing.assert_allclose(speed, 2.0 * factor, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(s["temperature"], 300.0 * factor, rtol=1e-4, atol=1e-3)
    # Lobes, not noise: the speed varies by a good part and smoothly with direction.
    assert speed.std() / speed.mean() > 0.15
    near = (d @ d.T) > 0.99
    spread_near = [speed[row].std() for row in near if row.sum() > 5]
    assert np.mean(spread_near) < 0.3 * speed.std()
    # Another seed, other lobes; none is a sphere again.
    other = make(device, max_particles=4096, emitters=(burst,), cooling=0.0, seed=4, **quiet())
    other.run_stages(["emit_particle"], dt=0.005)
    assert not np.allclose(np.sort(np.linalg.norm(by_slot(other.read_particles())["velocity"],
                                                  axis=1)), np.sort(speed), rtol=1e-2)
