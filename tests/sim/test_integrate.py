"""The integration (the report's stage 8, simulate_particle, run by the force pass): buoyancy,
wind, Euler, collisions with the spheres and the box, the write-back and the lifetime, against
the float64 reference; then the terms beyond the report's model."""

import numpy as np
import pytest
import sph_reference as ref
from simcase import PATHS, block, by_slot, make

from pywgsmoke import Simulation


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("air_drag", [0.0, 3.0])
def test_integrate_against_reference(device, air_drag, path):
    sim = make(device, sph_path=path, wind=(0.3, 0.0, -0.2), clamp_pressure=False,
               air_drag=air_drag)
    pos, vel, life = block(sim, 300, seed=5, speed=0.2)
    sim.set_particles(pos, vel, life)
    dt = 0.005
    sim.step(dt=dt)
    s = sim.read_particles()
    order = np.argsort(s.index)
    p = sim.params
    rho = ref.density(pos, p)
    force = ref.internal_force(pos, vel, rho, ref.pressure(rho, p), p)
    x, v = ref.integrate(pos, vel, rho, force, p, dt)
    np.testing.assert_allclose(s.velocity[order], v, rtol=0, atol=2e-4 * np.abs(v).max())
    np.testing.assert_allclose(s.position[order], x, rtol=0, atol=1e-6)
    np.testing.assert_allclose(s.lifetime[order], life - dt, rtol=1e-6)


def test_buoyancy_lifts_light_smoke_and_sinks_dense_smoke(device):
    # Two isolated particles: rho = m W(0) < rho0 rises; with rho0 below that it sinks.
    for rest_density, sign in ((0.59, +1), (0.2, -1)):
        sim = make(device, rest_density=rest_density, viscosity=0.0)
        sim.set_particles(np.array([[0.0, 0.7, 0.0]]), np.zeros((1, 3)), np.ones(1))
        sim.step(dt=0.005)
        s = sim.read_particles()
        rho = 0.362658
        expected = 5.0 * (rho - rest_density) * -9.81 / rho * 0.005
        np.testing.assert_allclose(s.velocity[0, 1], expected, rtol=1e-3)
        assert np.sign(s.velocity[0, 1]) == sign
        np.testing.assert_allclose(s.velocity[0, [0, 2]], 0.0, atol=1e-7)


def test_collisions_with_box_and_sphere(device):
    sphere = ((0.0, 0.6, 0.0), 0.1)
    sim = make(device, spheres=(sphere,), buoyancy=0.0, restitution=0.5)
    dt = 0.01
    # Far apart, so no SPH forces: each particle only moves and collides.
    pos = np.array([
        [0.3, 0.005, 0.3],     # falls through the floor
        [0.595, 0.9, -0.3],    # through the +x wall
        [-0.3, 1.3, -0.595],   # through the -z wall
        [0.0, 0.49, 0.0],      # up into the sphere from below
        [0.3, 1.495, 0.0],     # through the lid (closed box)
    ], np.float32)
    vel = np.array([[0, -1, 0], [1, 0, 0], [0, 0, -1], [0, 1.5, 0], [0, 1, 0]], np.float32)
    sim.set_particles(pos, vel, np.ones(5))
    sim.step(dt=dt)
    s = sim.read_particles()
    order = np.argsort(s.index)
    x, v = s.position[order], s.velocity[order]
    p = sim.params
    rx, rv = ref.integrate(pos, vel, np.full(5, 0.362658), np.zeros((5, 3)), p, dt)
    np.testing.assert_allclose(x, rx, atol=1e-6)
    np.testing.assert_allclose(v, rv, atol=1e-5)
    np.testing.assert_allclose(v[0], [0, 0.5, 0], atol=1e-5)
    np.testing.assert_allclose(v[1], [-0.5, 0, 0], atol=1e-5)
    np.testing.assert_allclose(v[2], [0, 0, 0.5], atol=1e-5)
    np.testing.assert_allclose(v[3], [0, -0.75, 0], atol=1e-5)
    np.testing.assert_allclose(v[4], [0, -0.5, 0], atol=1e-5)
    assert np.linalg.norm(x[3] - sphere[0]) >= sphere[1]
    assert (x >= np.asarray(p.domain_min)).all() and (x < np.asarray(p.domain_max)).all()


def test_open_top_returns_particles_to_deadlist(device):
    sim = make(device, walls="open-top", release_distance=0.0, buoyancy=0.0)
    pos = np.array([[0.0, 1.495, 0.0], [0.2, 0.5, 0.2]], np.float32)
    vel = np.array([[0, 1, 0], [0, 1, 0]], np.float32)
    sim.set_particles(pos, vel, np.ones(2))
    sim.step(dt=0.01)
    s = sim.read_particles()
    assert s.index.tolist() == [1]
    assert sim.dead_count == sim.capacity - 1


def test_switches_and_spheres_follow_set_params(device):
    # Open top, pressure clamp and the sphere count are pipeline constants: set_params must
    # remake the pipelines, and a step then behaves as a new Simulation with those params.
    sphere = ((0.0, 0.6, 0.0), 0.1)
    pos = np.array([[0.3, 1.495, 0.0], [0.0, 0.49, 0.0]], np.float32)
    vel = np.array([[0, 1, 0], [0, 1.5, 0]], np.float32)
    sim = make(device, buoyancy=0.0)
    sim.set_particles(pos, vel, np.ones(2))
    sim.step(dt=0.01)
    closed = sim.read_particles()
    assert len(closed) == 2 and closed.position[:, 1].max() < 1.5  # kept under the lid
    changed = sim.params.replace(walls="open-top", release_distance=0.0, spheres=(sphere,))
    sim.set_params(changed)
    sim.set_particles(pos, vel, np.ones(2))
    sim.step(dt=0.01)
    s = sim.read_particles()
    fresh = Simulation(changed, device=device)
    fresh.set_particles(pos, vel, np.ones(2))
    fresh.step(dt=0.01)
    f = fresh.read_particles()
    assert s.index.tolist() == f.index.tolist() == [1]  # the first left through the open top
    np.testing.assert_array_equal(s.position, f.position)
    assert np.linalg.norm(s.position[0] - sphere[0]) >= sphere[1]  # pushed out of the sphere


# ---------------------------------------------------------------------------------------------
# Beyond the report's model: heat, the air (wind, gusts, turbulence), dissipation


def assert_step_matches_reference(got, pos, vel, p, dt, temperature, time=0.0):
    """A step's velocities and positions against the float64 reference's (velocities to 2e-4
    of the largest, positions to 2 um); returns its (rho, force, x, v)."""
    rho = ref.density(pos, p)
    force = ref.internal_force(pos, vel, rho, ref.pressure(rho, p), p)
    x, v = ref.integrate(pos, vel, rho, force, p, dt, temperature, time=time)
    np.testing.assert_allclose(got["velocity"], v, rtol=0, atol=2e-4 * np.abs(v).max())
    np.testing.assert_allclose(got["position"], x, rtol=0, atol=2e-6)
    return rho, force, x, v


@pytest.mark.parametrize("path", PATHS)
def test_extensions_against_reference(device, path):
    # Every term at once, at a moment inside a gust and between two noise fields, beside a
    # sphere (the turbulence ramps down toward it).
    sphere = ((0.12, 0.75, 0.0), 0.06)
    sim = make(device, sph_path=path, clamp_pressure=False, air_drag=2.5, wind=(0.1, 0.0, 0.0),
               wind_velocity=(0.4, 0.0, -0.2), gust=0.3, gust_period=1.5, turbulence=0.4,
               turbulence_scale=0.2, turbulence_period=1.3, cooling=0.7, dissipation=0.5,
               spheres=(sphere,), seed=5)
    pos, vel, life = block(sim, 300, seed=5, speed=0.2)
    rng = np.random.default_rng(9)
    temperature = rng.uniform(0.0, 120.0, len(pos))
    smoke = rng.uniform(0.2, 1.0, len(pos))
    sim.set_particles(pos, vel, life, temperature=temperature, smoke=smoke)
    sim.time = 3.7
    dt = 0.005
    sim.step(dt=dt)
    got = by_slot(sim.read_particles())
    p = sim.params
    rho, force, x, v = assert_step_matches_reference(got, pos, vel, p, dt, temperature, 3.7)
    np.testing.assert_allclose(got["temperature"], temperature * np.exp(-0.7 * dt), rtol=1e-6)
    np.testing.assert_allclose(got["smoke"], smoke * np.exp(-0.5 * dt), rtol=1e-6)
    np.testing.assert_allclose(got["age"], dt, rtol=1e-6)
    # Each term really acted: without the air and the heat the velocities differ by far more
    # than the tolerance.
    report_x, report_v = ref.integrate(pos, vel, rho, force, p.replace(
        air_drag=0.0, turbulence=0.0), dt)
    assert np.abs(report_v - v).max() > 50 * 2e-4 * np.abs(v).max()


@pytest.mark.parametrize("path", PATHS)
def test_stratified_ambient_against_reference(device, path):
    # The block straddles the inversion: the half above it feels the warmer air aloft in its
    # buoyancy and cools toward it.
    sim = make(device, sph_path=path, clamp_pressure=False, air_drag=1.5, cooling=0.7,
               inversion_height=0.75, inversion_lapse=150.0)
    pos, vel, life = block(sim, 300, seed=7, speed=0.2)
    temperature = np.random.default_rng(3).uniform(0.0, 60.0, len(pos))
    sim.set_particles(pos, vel, life, temperature=temperature)
    dt = 0.005
    sim.step(dt=dt)
    got = by_slot(sim.read_particles())
    p = sim.params
    rho, force, x, v = assert_step_matches_reference(got, pos, vel, p, dt, temperature)
    np.testing.assert_allclose(got["temperature"], ref.cooled(temperature, pos, p, dt),
                               rtol=1e-5, atol=1e-4)
    ambient = ref.ambient_temperature(pos[:, 1], p)
    assert (ambient > 10.0).sum() > 50 and (ambient == 0.0).sum() > 50
    # The stratification really acted: in uniform air the velocities differ by ten times the
    # tolerance.
    _, uniform_v = ref.integrate(pos, vel, rho, force, p.replace(inversion_lapse=0.0), dt,
                                 temperature)
    assert np.abs(uniform_v - v).max() > 10 * 2e-4 * np.abs(v).max()


def test_warm_smoke_levels_out_under_an_inversion(device):
    # A warm particle that keeps its heat rises through the uniform air below the inversion,
    # slows above it, overshoots and settles, damped by the drag, where the air is as warm as
    # it: T' = lapse (y - height), y* = height + T' / lapse = 1.0 m. About that height it
    # oscillates at the buoyancy frequency N = sqrt(g beta lapse) = 1.28 rad/s.
    height, lapse, warm = 0.6, 50.0, 20.0
    settle = height + warm / lapse
    sim = make(device, buoyancy=0.0, air_drag=1.0, cooling=0.0, dt=0.01,
               inversion_height=height, inversion_lapse=lapse)
    sim.set_particles(np.array([[0.0, 0.3, 0.0]]), np.zeros((1, 3)), np.full(1, 100.0),
                      temperature=np.array([warm]))
    track = []
    for _ in range(24):
        sim.advance(0.5)
        s = sim.read_particles()
        track.append((float(s.position[0, 1]), float(s.velocity[0, 1])))
    y, vy = np.array(track).T
    crossing = np.argmax(y > height)
    assert vy[crossing] > 0.3  # rising fast through the uniform air
    top = np.argmax(y)
    assert top > crossing and vy[top] < 0.5 * vy[crossing]  # slowed above the inversion
    assert y.max() > settle + 0.05  # overshot: an oscillation about y*, not a creep up to it
    assert y.max() < 1.5 - 0.1  # and it never reached the lid
    np.testing.assert_allclose(y[-4:], settle, atol=0.02)
    assert np.abs(vy[-4:]).max() < 0.03
    np.testing.assert_allclose(s.temperature, warm, rtol=1e-6)


def test_hot_smoke_rises_and_cools(device):
    # An isolated hot particle in still air, no density buoyancy: it rises at the terminal
    # speed g beta T' / drag as long as it is hot, slower as it cools.
    sim = make(device, buoyancy=0.0, air_drag=4.0, cooling=0.5, thermal_expansion=1 / 300)
    sim.set_particles(np.array([[0.0, 0.3, 0.0]]), np.zeros((1, 3)), np.full(1, 10.0),
                      temperature=np.array([90.0]))
    speeds = []
    for _ in range(4):
        sim.advance(0.5)
        speeds.append(float(sim.read_particles().velocity[0, 1]))
    s = sim.read_particles()
    np.testing.assert_allclose(s.temperature, 90.0 * np.exp(-0.5 * 2.0), rtol=1e-4)
    terminal = 9.81 / 300 * s.temperature[0] / 4.0
    assert speeds == sorted(speeds, reverse=True) and speeds[-1] > 0
    # The drag keeps it near the terminal speed of its (lagging) temperature.
    np.testing.assert_allclose(speeds[-1], terminal, rtol=0.15)


def test_drag_carries_smoke_with_the_wind(device):
    sim = make(device, buoyancy=0.0, air_drag=3.0, wind_velocity=(1.0, 0.0, 0.5))
    sim.set_particles(np.array([[-0.5, 0.7, 0.0]]), np.zeros((1, 3)), np.full(1, 10.0))
    steps = sim.advance(0.8)  # before it reaches a wall
    # Euler steps of dv/dt = drag (w - v): v = w (1 - (1 - drag dt)^steps), 91 % of the wind.
    gained = 1.0 - (1.0 - 3.0 * 0.8 / steps) ** steps
    assert gained > 0.9
    np.testing.assert_allclose(sim.read_particles().velocity[0], np.array([1.0, 0.0, 0.5]) * gained,
                               rtol=1e-4, atol=1e-6)


def test_dissipation_thins_emitted_smoke_with_age(device):
    sim = make(device, max_particles=4096, emit_rate=400.0, dissipation=0.8,
               emit_pattern="stream", buoyancy=0.0)
    sim.advance(1.5)
    s = sim.read_particles()
    assert len(s) > 400
    np.testing.assert_allclose(s.smoke, np.exp(-0.8 * s.age), rtol=2e-4)
    assert s.smoke.min() < 0.35 and s.smoke.max() > 0.95


def test_set_params_remakes_only_what_the_change_needs(device):
    # A slider tick on a live parameter rewrites the uniforms only; a switch compiled into the
    # shaders remakes the kernels over the same buffers; a new domain remakes the buffers.
    from pywgsmoke.sim.simulation import change_cost

    sim = make(device, buoyancy=0.0)
    buffers, kernels = dict(sim.buffers), sim.kernels
    sim.set_params(sim.params.replace(viscosity=0.05, wind=(0.1, 0.0, 0.0)))
    assert change_cost(sim.params, sim.params.replace(viscosity=0.2)) == "live"
    assert sim.kernels is kernels and sim.buffers == buffers
    sim.set_params(sim.params.replace(walls="open-top"))
    assert sim.kernels is not kernels and sim.buffers == buffers
    kernels = sim.kernels
    sim.set_params(sim.params.replace(domain_max=(0.6, 1.6, 0.6)))
    assert sim.kernels is not kernels
    assert sim.buffers["cell_counts"] is not buffers["cell_counts"]
    # After each kind of change a step is that of a new Simulation with the same params.
    pos = np.array([[0.3, 1.2, 0.0], [0.0, 0.49, 0.0]], np.float32)
    vel = np.array([[0, 1, 0], [0, 1.5, 0]], np.float32)
    sim.set_params(sim.params.replace(viscosity=0.02))
    sim.set_particles(pos, vel, np.ones(2))
    sim.step(dt=0.01)
    fresh = Simulation(sim.params, device=device)
    fresh.set_particles(pos, vel, np.ones(2))
    fresh.step(dt=0.01)
    np.testing.assert_array_equal(sim.read_particles().position,
                                  fresh.read_particles().position)
