"""The force pass (the report's stage 7: pressure, eq. 5, and viscosity, eq. 8): its properties
on both SPH paths, and the lane path's neighbour list, whose sums must be the grid search's to
the bit."""

import numpy as np
import pytest
from simcase import (
    NO_WIDE,
    PATHS,
    assert_sph_matches_reference,
    block,
    by_slot,
    dense_groups_of,
    make,
)

from pywgsmoke.sim.layout import SORTED_DTYPE


@pytest.mark.parametrize("path", PATHS)
def test_coincident_particles_get_finite_opposite_forces(device, path):
    sim = make(device, sph_path=path)
    pos = np.array([[0.1, 0.7, 0.1], [0.1, 0.7, 0.1], [0.13, 0.7, 0.1]], np.float32)
    sim.set_particles(pos, np.zeros((3, 3)), np.ones(3))
    sim.step(dt=1e-4)
    s = sim.read_particles()
    assert np.isfinite(s.force).all()
    order = np.argsort(s.index)
    f = s.force[order]
    assert np.linalg.norm(f[0] - f[1]) > 0  # pushed apart, not stuck together
    acc = f / s.density[order][:, None]
    np.testing.assert_allclose(acc.sum(axis=0), 0.0, atol=1e-4 * np.abs(acc).max())


@pytest.mark.parametrize("path", PATHS)
def test_internal_forces_conserve_momentum(device, path):
    sim = make(device, sph_path=path, viscosity=0.05)
    pos, vel, life = block(sim, 500, seed=7, speed=0.3)
    sim.set_particles(pos, vel, life)
    sim.step(dt=1e-4)
    s = sim.read_particles()
    acc = s.force / s.density[:, None]  # a_i = f_i / rho_i: antisymmetric pair terms
    total = np.abs(acc.astype(np.float64).sum(axis=0))
    magnitude = np.abs(acc).sum(axis=0)
    assert (magnitude > 0).all()
    assert (total < 1e-4 * magnitude).all(), (total, magnitude)


def test_neighbour_list_gives_the_grid_search_sums_exactly(device):
    results = []
    for listed in (True, False):
        sim = make(device, neighbour_list=listed, clamp_pressure=False)
        assert sim.sph.neighbour_list is listed
        pos, vel, life = block(sim, 500, seed=31, speed=0.2)
        sim.set_particles(pos, vel, life)
        sim.step(dt=1e-4)
        s = sim.read_particles()
        results.append(s.force[np.argsort(s.index)])
    # The list holds the pairs in the grid search's order: the same sums to the bit.
    np.testing.assert_array_equal(results[0], results[1])
    assert np.abs(results[0]).max() > 0


def decode_neighbour_list(sim, n):
    """Per sorted particle: its listed neighbours in list order, or None for LIST_OVERFLOW."""
    from pywgsmoke.sim.lanes import (
        EIGHT_LANE_ENTRIES,
        LIST_OVERFLOW,
        LIST_WINDOW,
        NEIGHBOUR_ENTRIES,
    )

    refs = sim.read_buffer("list_refs", np.uint32, 2 * n).reshape(n, 2)
    pairs = sim.read_buffer("neighbours", np.uint32).reshape(-1, 2).astype(np.int64)
    lists = []
    for base, word in refs:
        if word == LIST_OVERFLOW:
            lists.append(None)
            continue
        count, lane, held = word & 0xFF, (word >> 8) & 7, word >> 16
        alone, eight = word >> 11 & 1, word >> 12 & 1
        entries = EIGHT_LANE_ENTRIES if eight else NEIGHBOUR_ENTRIES
        assert lane < 4 or eight
        listed = []
        assert held >> (entries - 1) == 0  # never the spare slot
        for k in range(entries - 1):
            if held >> k & 1:
                if alone:  # entries (first, bits), two to a vec4
                    first, bits = pairs[2 * base + k]
                else:  # slots (first, lanes 0 | 1 << 16, first, lanes 2 | 3 << 16) [4-7]
                    vec4 = base + (2 * k + lane // 4 if eight else k)
                    first, lanes = pairs[2 * vec4 + (lane // 2) % 2]
                    assert first == pairs[2 * vec4 + 1 - (lane // 2) % 2][0]
                    bits = lanes >> (16 * (lane % 2)) & 0xFFFF
                assert bits != 0
                listed += [int(first) + b for b in range(LIST_WINDOW) if bits >> b & 1]
        assert len(listed) == count
        lists.append(listed)
    return lists


def test_neighbour_list_holds_exactly_the_pairs_within_h(device):

    sim = make(device, wide_cell=NO_WIDE)  # the few cells of ten or more would have no list
    n = 500
    pos, vel, life = block(sim, n, seed=7)
    sim.set_particles(pos, vel, life)
    sim.step(dt=1e-4)
    sorted_pos = sim.read_buffer("sorted", SORTED_DTYPE, n)["position"].astype(np.float64)
    lists = decode_neighbour_list(sim, n)
    h2 = sim.params.smoothing_radius ** 2
    d2 = ((sorted_pos[:, None, :] - sorted_pos[None, :, :]) ** 2).sum(axis=2)
    near = (d2 < h2) & ~np.eye(n, dtype=bool)
    assert near.sum(axis=1).mean() > 5  # a real test: the block is at rest density
    for i, listed in enumerate(lists):
        assert listed is not None
        # Every neighbour once, none else, in ascending order within each window.
        assert len(listed) == near[i].sum()
        assert sorted(listed) == list(np.flatnonzero(near[i]))


@pytest.mark.parametrize("cells_per_h, spacing", [(1, (0.121, 0.058)), (2, (0.061, 0.04))])
def test_particles_alone_in_their_groups_keep_their_lists(device, cells_per_h, spacing):
    from pywgsmoke.sim.lanes import LIST_SLOTS

    # A lattice coarser than two cells in x (a group range is a pair of x-neighbour cells) and
    # a little coarser than a cell in y and z: nearly every particle is alone in its group
    # (with half the list room of a bigger group). With cells of h/2 a particle has neighbours
    # in more rows than a bigger group's slots would fit in its room.
    side = 9
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)
    step = np.array([spacing[0], spacing[1], spacing[1]])
    pos = (np.array([-0.5, 0.4, -0.25]) + step * grid).astype(np.float32)
    n = len(pos)
    sim = make(device, max_particles=n, clamp_pressure=False, cells_per_h=cells_per_h)
    rng = np.random.default_rng(4)
    vel = (rng.standard_normal((n, 3)) * 0.1).astype(np.float32)
    sim.set_particles(pos, vel, np.ones(n))
    sim.step(dt=1e-4)
    refs = sim.read_buffer("list_refs", np.uint32, 2 * n).reshape(n, 2)
    assert (refs[:, 1] >> 11 & 1).mean() > 0.8  # mostly particles alone
    sorted_pos = sim.read_buffer("sorted", SORTED_DTYPE, n)["position"].astype(np.float64)
    lists = decode_neighbour_list(sim, n)
    d2 = ((sorted_pos[:, None, :] - sorted_pos[None, :, :]) ** 2).sum(axis=2)
    near = (d2 < sim.params.smoothing_radius ** 2) & ~np.eye(n, dtype=bool)
    assert near.sum(axis=1).min() >= 2 and near.sum(axis=1).mean() > 3
    for i, listed in enumerate(lists):
        assert listed is not None and sorted(listed) == list(np.flatnonzero(near[i]))
    if cells_per_h == 2:  # some particle alone needs more windows than a group layout's room
        assert max(bin(w >> 16).count("1") for w in refs[:, 1]) > LIST_SLOTS
    assert_sph_matches_reference(by_slot(sim.read_particles()), pos, vel, sim.params)


def test_overfull_neighbour_lists_fall_back_to_the_grid(device):
    from pywgsmoke.sim.lanes import LIST_OVERFLOW, LIST_WINDOW, NEIGHBOUR_ENTRIES

    n = 600
    sim = make(device, clamp_pressure=False, max_particles=n)
    p = sim.params
    # A dense clump inside a 2x2x2 block of cells: each particle sees at most 4 occupied rows
    # of ~150 candidates, far more than NEIGHBOUR_ENTRIES windows.
    assert n / 4 / LIST_WINDOW * 4 > NEIGHBOUR_ENTRIES
    rng = np.random.default_rng(5)
    pos = (np.array([0.0, 0.7, 0.0]) + (rng.random((n, 3)) - 0.5) * 0.05).astype(np.float32)
    vel = (rng.standard_normal((n, 3)) * 0.1).astype(np.float32)
    sim.set_particles(pos, vel, np.ones(n))
    sim.step(dt=1e-4)
    refs = sim.read_buffer("list_refs", np.uint32, 2 * n).reshape(n, 2)
    assert (refs[:, 1] == LIST_OVERFLOW).all()
    # Every group went to the grid-search force pass, most of them as wide groups (the cells
    # hold far more than eight).
    firsts, dense = dense_groups_of(sim)
    assert n / 8 <= len(firsts) == dense
    assert int(sim.read_counters()["wide_groups"]) > len(firsts) / 2
    assert_sph_matches_reference(by_slot(sim.read_particles()), pos, vel, p)


def test_dense_groups_beside_listed_particles(device):
    # A clump whose lists overflow beside a block whose lists fit: each particle's force comes
    # from exactly one of the two force passes, and both give the sums of the grid search (the
    # same step without a list) to the bit.
    from pywgsmoke.sim.lanes import LIST_OVERFLOW

    rng = np.random.default_rng(8)
    clump = (np.array([0.2, 0.9, 0.1]) + (rng.random((300, 3)) - 0.5) * 0.05)
    clump_vel = rng.standard_normal((300, 3)) * 0.1
    results = []
    for listed in (True, False):
        sim = make(device, neighbour_list=listed, clamp_pressure=False, max_particles=1024)
        pos, vel, life = block(sim, 500, seed=12, speed=0.2)
        pos = np.concatenate([pos, clump]).astype(np.float32)
        vel = np.concatenate([vel, clump_vel]).astype(np.float32)
        n = len(pos)
        sim.set_particles(pos, vel, np.ones(n, np.float32))
        sim.step(dt=1e-4)
        refs = sim.read_buffer("list_refs", np.uint32, 2 * n).reshape(n, 2)
        over = refs[:, 1] == LIST_OVERFLOW
        firsts, dense = dense_groups_of(sim)
        assert dense == over[firsts].sum()
        if listed:
            assert 300 <= over.sum() < n  # the clump overflows, the block does not
        else:
            assert over.all()
        s = sim.read_particles()
        results.append(s.force[np.argsort(s.index)])
    np.testing.assert_array_equal(results[0], results[1])
    assert np.abs(results[0]).max() > 0


def test_neighbour_list_can_be_switched_live(device):
    sim = make(device, neighbour_list=False)
    pos, vel, life = block(sim, 300, seed=41)
    sim.set_particles(pos, vel, life)
    sim.step(dt=1e-4)
    off = sim.read_particles().force
    sim.set_particles(pos, vel, life)
    sim.set_params(sim.params.replace(neighbour_list=True))
    assert sim.sph.neighbour_list and sim.buffers["neighbours"].size > 16
    sim.step(dt=1e-4)
    np.testing.assert_array_equal(sim.read_particles().force, off)
