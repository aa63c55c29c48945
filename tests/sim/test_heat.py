"""The heat mixing between neighbours (SimParams.heat_mixing, docs/physics.md): the force
pass's pair sum dT'_i/dt = alpha sum_j m (T'_j - T'_i) / rho_j lap W_visc(r_ij) on both SPH
paths against the float64 reference, each particle's relaxation toward its neighbours' mean
taken exactly over the step, and what it must do to the heat."""

import numpy as np
import pytest
import sph_reference as ref
from simcase import PATHS, block, by_slot, make

#: A step long enough for the mixing to move a good share of the heat (k dt about 0.2, where the
#: exact step is 10 % short of the explicit one), short enough that T' stays far from its
#: float32 rounding.
DT = 0.005
KAPPA = 0.01


def hot_block(sim, n=400, seed=3):
    pos, vel, life = block(sim, n, seed=seed, speed=0.1)
    rng = np.random.default_rng(seed + 7)
    return pos, vel, life, (rng.random(n) * 100.0).astype(np.float32)


def step_heat(sim, pos, vel, life, temperature, dt=DT):
    sim.set_particles(pos, vel, life, temperature=temperature)
    sim.step(dt=dt)
    return by_slot(sim.read_particles())


def assert_heat_matches_reference(got, pos, temperature, params, dt=DT):
    """The step's change of T' against the reference's (the report's model has no cooling), to
    2e-4 of its largest, as the force is compared."""
    rho = ref.density(pos, params)
    want = ref.heat_change(pos, rho, temperature, params, dt)
    # The exact step differs from the explicit one by far more than the tolerance.
    explicit = dt * ref.heat_rate(pos, rho, temperature, params)
    assert np.abs(explicit - want).max() > 20 * 2e-4 * np.abs(want).max()
    change = got["temperature"].astype(np.float64) - temperature
    scale = np.abs(want).max()
    assert scale > 1.0, "a test of the mixing needs neighbours of different T'"
    np.testing.assert_allclose(change, want, rtol=0, atol=2e-4 * scale)


@pytest.mark.parametrize("entrainment", [0.0, 1.0])
@pytest.mark.parametrize("path", PATHS)
def test_heat_mixing_against_reference(device, path, entrainment):
    sim = make(device, sph_path=path, heat_mixing=KAPPA, entrainment=entrainment)
    pos, vel, life, temperature = hot_block(sim)
    got = step_heat(sim, pos, vel, life, temperature)
    assert_heat_matches_reference(got, pos, temperature, sim.params)


def test_heat_mixing_of_dense_groups_by_grid_search(device):
    # A clump whose lists overflow (the lane path's force by grid search) beside a block whose
    # lists fit: the reference's rates, and with or without the list the same T' to the bit.
    rng = np.random.default_rng(8)
    clump = np.array([0.2, 0.9, 0.1]) + (rng.random((300, 3)) - 0.5) * 0.05
    clump_heat = rng.random(300) * 50.0
    results = []
    for listed in (True, False):
        sim = make(device, neighbour_list=listed, heat_mixing=KAPPA)
        pos, vel, life, temperature = hot_block(sim, 500, seed=12)
        pos = np.concatenate([pos, clump]).astype(np.float32)
        vel = np.concatenate([vel, np.zeros((300, 3))]).astype(np.float32)
        temperature = np.concatenate([temperature, clump_heat]).astype(np.float32)
        got = step_heat(sim, pos, vel, np.ones(len(pos)), temperature)
        assert_heat_matches_reference(got, pos, temperature, sim.params)
        results.append(got["temperature"])
    np.testing.assert_array_equal(results[0], results[1])


def test_both_paths_mix_alike(device):
    got = []
    for path in PATHS:
        sim = make(device, sph_path=path, heat_mixing=KAPPA)
        got.append(step_heat(sim, *hot_block(sim, seed=5))["temperature"])
    np.testing.assert_allclose(got[0], got[1], rtol=0, atol=1e-4)


@pytest.mark.parametrize("path", PATHS)
def test_total_heat_is_kept_in_a_closed_box(device, path):
    # Each pair moves m (T'_j - T'_i) lap W between its two, weighted 1 / rho_j one way and
    # 1 / rho_i the other: the total is kept up to the two densities' difference, small
    # beside the heat that moves. Without entrainment no heat goes to the air.
    sim = make(device, sph_path=path, heat_mixing=KAPPA, entrainment=0.0)
    pos, vel, life, temperature = hot_block(sim, 500, seed=9)
    got = step_heat(sim, pos, vel, life, temperature)
    change = got["temperature"].astype(np.float64) - temperature
    moved = np.abs(change).sum()
    assert moved > 100.0
    assert abs(change.sum()) < 0.05 * moved, (change.sum(), moved)
    assert abs(change.sum()) < 2e-3 * temperature.sum()


@pytest.mark.parametrize("path", PATHS)
def test_a_hot_particle_warms_its_cold_neighbours(device, path):
    # A cubic lattice of spacing 0.04 m (its 6 nearest and 12 next-nearest points within
    # h = 0.06 m), hot in the middle.
    side = 5
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pos = (np.array([-0.08, 0.6, -0.08]) + 0.04 * grid).astype(np.float32)
    n = len(pos)
    middle = n // 2
    temperature = np.zeros(n, np.float32)
    temperature[middle] = 100.0
    sim = make(device, sph_path=path, heat_mixing=KAPPA, entrainment=0.0)
    got = step_heat(sim, pos, np.zeros((n, 3)), np.ones(n), temperature)
    t = got["temperature"].astype(np.float64)
    r = np.linalg.norm(pos - pos[middle], axis=1)
    near = (r > 0) & (r < sim.params.smoothing_radius)
    assert near.sum() == 18
    assert 0.0 < t[middle] < 100.0
    assert (t[near] > 0).all()
    assert (t[~near & (r > 0)] == 0).all()
    # The nearest warm most; what they gain is what the middle lost, up to the densities'
    # difference.
    assert t[near & (r < 0.041)].min() > t[near & (r > 0.041)].max()
    np.testing.assert_allclose(t[near].sum(), 100.0 - t[middle], rtol=0.05)
    assert_heat_matches_reference(got, pos, temperature, sim.params)


def test_no_mixing_leaves_each_particle_its_heat(device):
    sim = make(device, heat_mixing=0.0, cooling=0.4)
    pos, vel, life, temperature = hot_block(sim)
    got = step_heat(sim, pos, vel, life, temperature)
    np.testing.assert_array_equal(
        got["temperature"], temperature * np.float32(np.exp(-0.4 * DT)))


def test_mixing_then_cooling(device):
    # The cooling factor is the same for all, the mixing linear in T': the step's T' is
    # (T' + dt rate) exp(-cooling dt).
    sim = make(device, heat_mixing=KAPPA, cooling=2.0)
    pos, vel, life, temperature = hot_block(sim)
    got = step_heat(sim, pos, vel, life, temperature)
    rho = ref.density(pos, sim.params)
    change = ref.heat_change(pos, rho, temperature, sim.params, DT)
    want = (temperature + change) * np.exp(-2.0 * DT)
    np.testing.assert_allclose(got["temperature"], want, rtol=0,
                               atol=2e-4 * np.abs(change).max())


@pytest.mark.parametrize("path", PATHS)
def test_a_long_step_of_strong_mixing_stays_within_the_neighbours_heat(device, path):
    # k dt of 20 and more: an explicit step would throw T' far past its neighbours' mean and
    # grow without bound; the exact step leaves every T' between the coldest and the hottest
    # (each new T' lies between the old one and its neighbours' mean) and evens it out.
    sim = make(device, sph_path=path, heat_mixing=0.4)
    pos, vel, life, temperature = hot_block(sim, 500, seed=4)
    dt = 0.1
    got = step_heat(sim, pos, np.zeros_like(vel), life, temperature, dt=dt)
    rho = ref.density(pos, sim.params)
    _, k = ref.heat_mixing(pos, rho, temperature, sim.params)
    assert np.median(k * dt) > 20
    t = got["temperature"]
    assert t.min() >= temperature.min() - 1e-3 and t.max() <= temperature.max() + 1e-3
    assert t.std() < 0.6 * temperature.std()  # each T' about its neighbours' mean
    assert_heat_matches_reference(got, pos, temperature, sim.params, dt=dt)


@pytest.mark.parametrize("path", PATHS)
def test_entrainment_cools_the_smoke_from_its_edge(device, path):
    # A block of smoke, all of it 50 K warm: mixing among itself changes nothing, the air
    # around it takes heat from the particles near its surface, the most from the most
    # exposed; the interior keeps most of its heat.
    sim = make(device, sph_path=path, heat_mixing=KAPPA, entrainment=1.0)
    pos, vel, life = block(sim, 1000, seed=2)
    temperature = np.full(len(pos), 50.0, np.float32)
    got = step_heat(sim, pos, vel, life, temperature)
    assert_heat_matches_reference(got, pos, temperature, sim.params)
    t = got["temperature"].astype(np.float64)
    center = pos.mean(axis=0)
    depth = (np.abs(pos - center).max(axis=1))
    side = depth.max()
    inner, outer = depth < 0.5 * side, depth > side - 0.5 * sim.params.smoothing_radius
    # (The random block has holes inside too, where a little air mixes in.)
    loss = 50.0 - t
    assert loss[outer].mean() > 2 * loss[inner].mean() > 0.0
    assert (t <= 50.0 + 1e-4).all()


def test_a_lone_hot_particle_takes_the_airs_temperature(device):
    # No neighbour: its whole kernel is air, it relaxes toward the ambient at the rate
    # alpha (15 / h^2 - m / rho0 lap W_visc(0)), exactly over the step.
    sim = make(device, heat_mixing=KAPPA, entrainment=1.0, inversion_height=0.3,
               inversion_lapse=20.0)
    p = sim.params
    pos = np.array([[0.0, 0.8, 0.0]], np.float32)
    got = step_heat(sim, pos, np.zeros((1, 3)), np.ones(1), np.array([40.0], np.float32))
    h = p.smoothing_radius
    k = KAPPA * (15 / h**2 - p.particle_mass / p.rest_density * 45 / (np.pi * h**5))
    ambient = 20.0 * (0.8 - 0.3)
    want = ambient + (40.0 - ambient) * np.exp(-k * DT)
    np.testing.assert_allclose(got["temperature"], [want], rtol=2e-5)
