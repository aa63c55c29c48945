"""The density pass (the report's stages 5 and 6: density, eq. 2, and pressure, eq. 6) of both
SPH paths against the float64 reference; one step's force (eqs. 5 and 8) with it, since the
reference needs the densities of the same positions."""

import numpy as np
import pytest
import sph_reference as ref
from simcase import NO_WIDE, PATHS, assert_sph_matches_reference, block, make, step_once

from pywgsmoke import SimParams


@pytest.mark.parametrize("grid_sort", ["counting", "bitonic"])
@pytest.mark.parametrize("clamp", [True, False], ids=["clamped", "eq6"])
@pytest.mark.parametrize("path", PATHS)
def test_one_step_against_reference(device, path, clamp, grid_sort):
    sim = make(device, sph_path=path, clamp_pressure=clamp, grid_sort=grid_sort)
    pos, vel, life = block(sim, 400)
    got = step_once(sim, pos, vel, life)
    assert len(got["index"]) == 400
    expected = assert_sph_matches_reference(got, pos, vel, sim.params)
    rho0 = sim.params.rest_density
    assert expected["density"].mean() > 1.3 * rho0  # random placement: about 62 % above rho0
    if not clamp:
        assert (expected["pressure"] < 0).any(), "the eq. 6 case must contain negative pressures"


@pytest.mark.parametrize("path", PATHS)
def test_self_term_density_of_an_isolated_particle(device, path):
    sim = make(device, sph_path=path)
    got = step_once(sim, np.array([[0.0, 0.7, 0.0]]), np.zeros((1, 3)), np.ones(1))
    # m W_poly6(0) = 0.3627 kg/m^3: never zero.
    np.testing.assert_allclose(got["density"], [0.362658], rtol=1e-4)
    np.testing.assert_allclose(got["force"], 0.0, atol=1e-12)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("cells_per_h", [2, 3])
def test_finer_grid_gives_the_same_sums(device, cells_per_h, path):
    sim = make(device, sph_path=path, cells_per_h=cells_per_h, clamp_pressure=False)
    pos, vel, life = block(sim, 400, seed=21)
    assert_sph_matches_reference(step_once(sim, pos, vel, life), pos, vel, sim.params)


def test_wide_groups_give_the_narrow_sums(device):
    # Cells of wide_cell or more particles get wide density groups (eight lanes, no list): the
    # same densities, pressures and forces to the bit as the narrow groups, in a clump and
    # around it (8 here: more cells than the default's 10).
    rng = np.random.default_rng(17)
    clump = (np.array([0.1, 0.8, -0.1]) + rng.standard_normal((700, 3)) * 0.04).astype(np.float32)
    vel = (rng.standard_normal(clump.shape) * 0.1).astype(np.float32)
    results = []
    for wide_cell in (8, NO_WIDE):
        sim = make(device, wide_cell=wide_cell, clamp_pressure=False)
        sim.set_particles(clump, vel, np.ones(len(clump), np.float32))
        sim.step(dt=1e-4)
        wide = int(sim.read_counters()["wide_groups"])
        assert (wide > 10) == (wide_cell == 8), wide
        s = sim.read_particles()
        order = np.argsort(s.index)
        results.append((s.density[order], s.pressure[order], s.force[order]))
    for a, b in zip(*results):
        np.testing.assert_array_equal(a, b)
    p = sim.params
    rho = ref.density(clump, p)
    np.testing.assert_allclose(results[0][0], rho, rtol=1e-4)


@pytest.mark.parametrize("bad", [7, 0, -1, 2.5, True, 1 << 31])
def test_wide_cell_below_eight_is_refused(device, bad):
    # The wide groups' list has room for n / 4: cells of fewer than eight could overflow it.
    with pytest.raises(ValueError, match=f"wide_cell={bad!r}"):
        SimParams(wide_cell=bad)
