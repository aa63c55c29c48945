"""The grid build (the report's stages 2-4): grid_particle_divide, the sort of the GridList and
grid_particle_find_start, by the counting build and by the report's bitonic build, against numpy.
"""

import numpy as np
import pytest
import sph_reference as ref
from groups import group_ranges
from simcase import block, group_lists, make

from pywgsmoke.sim.lanes import GROUP_SIZE
from pywgsmoke.sim.layout import (
    DISPATCH_ARGS_DTYPE,
    PARTICLE_DTYPE,
    SIM_WORKGROUP,
    SORTED_DTYPE,
    counters_offset,
)


def test_divide_cells_and_outside_particles(device):
    sim = make(device, max_particles=64, grid_sort="bitonic")
    p = sim.params
    inside = np.array([[0.0, 0.5, 0.0], [-0.59, 0.01, -0.59], [0.59, 1.49, 0.59],
                       [0.1, 0.71, -0.31], [0.1, 0.71, -0.31]], np.float32)
    outside = np.array([[0.0, -0.01, 0.0], [0.61, 0.5, 0.0], [0.0, 1.6, 0.0],
                        [0.0, 0.5, -0.7]], np.float32)
    pos = np.concatenate([inside[:2], outside[:2], inside[2:], outside[2:]])
    is_inside = np.array([1, 1, 0, 0, 1, 1, 1, 0, 0], bool)
    n = len(pos)
    sim.set_particles(pos, np.zeros((n, 3)), np.ones(n))
    sim.run_stages(["grid_particle_divide"])

    c = sim.read_counters()
    assert c["grid"] == is_inside.sum()
    assert c["dead"] == sim.capacity - is_inside.sum()
    keys = sim.read_buffer("grid_keys", np.uint32, int(c["grid"]))
    values = sim.read_buffer("grid_values", np.uint32, int(c["grid"]))
    got = sorted(zip(values.tolist(), keys.tolist()))
    slots = np.flatnonzero(is_inside)
    want = sorted(zip(slots.tolist(), ref.cell_index(pos[slots], p, sim.read_grid()).tolist()))
    assert got == want
    # The particles outside went back to DeadList: lifetime 0 and their slots on the stack.
    state = sim.read_particles()
    assert sorted(state.index.tolist()) == slots.tolist()
    dead = sim.read_buffer("dead_list", np.uint32, int(c["dead"]))
    assert set(np.flatnonzero(~is_inside).tolist()) <= set(dead.tolist())


@pytest.mark.parametrize("grid_sort", ["bitonic", "counting"])
def test_divide_ignores_dead_slots(device, grid_sort):
    sim = make(device, max_particles=256, grid_sort=grid_sort)
    sim.set_particles(np.array([[0.0, 0.5, 0.0]]), np.zeros((1, 3)), np.ones(1))
    sim.run_stages(["grid_particle_divide", "sort_grid"])
    c = sim.read_counters()
    assert c["grid"] == 1 and c["dead"] == 255


def test_find_start_ranges_and_sorted_copy(device):
    sim = make(device, max_particles=32, grid_sort="bitonic")
    rng = np.random.default_rng(3)
    n = 20
    pool = np.zeros(sim.capacity, PARTICLE_DTYPE)
    pool["position"][:n] = rng.random((n, 3))
    pool["velocity"][:n] = rng.random((n, 3)) - 0.5
    pool["lifetime"][:n] = np.arange(1, n + 1)
    sim.set_grid(dims=(10, 11, 12))
    num_cells = 10 * 11 * 12
    keys = np.sort(rng.choice([0, 5, 6, 7, 100, num_cells - 1], size=n)).astype(np.uint32)
    values = rng.permutation(n).astype(np.uint32)
    q = device.queue
    q.write_buffer(sim.buffers["pool"], 0, pool.tobytes())
    q.write_buffer(sim.buffers["grid_keys"], 0, keys.tobytes())
    q.write_buffer(sim.buffers["grid_values"], 0, values.tobytes())
    # Slots [0, n) in use: the stage runs over them (and stops at Counters.grid).
    pool_args = np.array([(1, 1, 1, n)], DISPATCH_ARGS_DTYPE)
    q.write_buffer(sim.buffers["pool_args"], 0, pool_args.tobytes())
    q.write_buffer(sim.buffers["counters"], counters_offset("grid"), np.uint32(n).tobytes())
    sim.run_stages(["grid_particle_find_start"])

    starts = sim.read_buffer("cell_starts", np.uint32, num_cells + 1)
    # Dense: an empty cell starts (and ends) where the next cell's particles start.
    all_cells = np.arange(num_cells)
    np.testing.assert_array_equal(starts[:-1], np.searchsorted(keys, all_cells, "left"))
    np.testing.assert_array_equal(starts[1:], np.searchsorted(keys, all_cells, "right"))
    # Each cell's slots come out ascending (the run-to-run order of atomics must not matter).
    ordered = values[np.lexsort((values, keys))]
    np.testing.assert_array_equal(sim.read_buffer("grid_values", np.uint32, n), ordered)
    assert not np.array_equal(ordered, values)  # the input was not ordered already
    copy = sim.read_buffer("sorted", SORTED_DTYPE, n)
    np.testing.assert_array_equal(copy["position"], pool["position"][ordered])
    np.testing.assert_array_equal(copy["velocity"], pool["velocity"][ordered])


@pytest.mark.parametrize("grid_sort", ["bitonic", "counting"])
def test_grid_after_sort_is_consistent(device, grid_sort):
    sim = make(device, grid_sort=grid_sort)
    pos, vel, life = block(sim, 500)
    sim.set_particles(pos, vel, life)
    sim.run_stages(["grid_particle_divide", "sort_grid", "grid_particle_find_start"])
    n = int(sim.read_counters()["grid"])
    assert n == 500
    keys = sim.read_buffer("grid_keys", np.uint32, n)
    values = sim.read_buffer("grid_values", np.uint32, n)
    assert (np.diff(keys.astype(np.int64)) >= 0).all()
    np.testing.assert_array_equal(np.sort(values), np.arange(n))
    np.testing.assert_array_equal(keys, ref.cell_index(pos[values], sim.params, sim.read_grid()))
    num_cells = sim.read_grid().num_cells
    starts = sim.read_buffer("cell_starts", np.uint32, num_cells + 1)
    all_cells = np.arange(num_cells)
    np.testing.assert_array_equal(starts[:-1], np.searchsorted(keys, all_cells, "left"))
    np.testing.assert_array_equal(starts[1:], np.searchsorted(keys, all_cells, "right"))
    copy = sim.read_buffer("sorted", SORTED_DTYPE, n)
    np.testing.assert_array_equal(copy["position"], pos[values])


def test_counting_and_bitonic_builds_agree(device):
    outside = np.array([[0.0, -0.5, 0.0], [2.0, 0.5, 0.0]], np.float32)
    results = {}
    for grid_sort in ("bitonic", "counting"):
        sim = make(device, grid_sort=grid_sort)
        pos, vel, life = block(sim, 600, seed=11)
        pos = np.concatenate([pos, outside])
        vel = np.concatenate([vel, np.zeros((2, 3), np.float32)])
        life = np.concatenate([life, np.ones(2, np.float32)])
        sim.set_particles(pos, vel, life)
        sim.run_stages(["grid_particle_divide", "sort_grid", "grid_particle_find_start"])
        c = sim.read_counters()
        n = int(c["grid"])
        keys = sim.read_buffer("grid_keys", np.uint32, n)
        values = sim.read_buffer("grid_values", np.uint32, n)
        grid = sim.read_grid()
        cells = sim.read_buffer("cell_starts", np.uint32, grid.num_cells + 1)
        args = sim.read_buffer("args", DISPATCH_ARGS_DTYPE, 1)[0]
        copy = sim.read_buffer("sorted", SORTED_DTYPE, n)
        eight, four, wide = group_lists(sim)
        for name, listed in (("group_args", eight), ("four_args", four), ("wide_args", wide)):
            assert sim.read_buffer(name, DISPATCH_ARGS_DTYPE, 1)[0]["count"] == len(listed)
        results[grid_sort] = (int(c["dead"]), n, keys, cells, values, tuple(args), copy, eight,
                              four, wide, grid)
    a, b = results["bitonic"], results["counting"]
    assert a[0] == b[0] and a[1] == b[1] == 600
    np.testing.assert_array_equal(a[2], b[2])
    np.testing.assert_array_equal(a[3], b[3])
    # Each cell ordered by slot: the very same GridList, whichever build made it.
    np.testing.assert_array_equal(a[4], b[4])
    for cell in np.unique(a[2]):
        assert (np.diff(a[4][a[2] == cell].astype(np.int64)) > 0).all()
    # DispatchArgs over the grid's particles (from group_dispatch_args, in both builds).
    assert a[5] == b[5] == (-(-600 // SIM_WORKGROUP), 1, 1, 600)
    np.testing.assert_array_equal(a[6], b[6])
    # Density groups: every GROUP_SIZE-th place of each cell, every 2 GROUP_SIZE-th of a cell
    # of wide_cell or more (the wide groups), from both builds.
    wide_cell = sim.params.wide_cell
    cells = list(zip(a[3][:-1], a[3][1:]))
    wide = [s for lo, hi in cells if hi - lo >= wide_cell
            for s in range(lo, hi, 2 * GROUP_SIZE)]
    assert a[10] == b[10]
    firsts, ends, _ = group_ranges(np.arange(len(a[3]) - 1), a[3], a[10].dims[0],
                                   wide_cell)
    ranges = sorted(set(zip(firsts.tolist(), ends.tolist())))
    narrow = sorted((s, hi) for lo, hi in ranges for s in range(lo, hi, 2 * GROUP_SIZE)
                    if s not in set(wide))
    # The narrow ones in two lists: more than GROUP_SIZE particles to the group's end, or not.
    eight = [s for s, end in narrow if s + GROUP_SIZE < end]
    four = [s for s, end in narrow if s + GROUP_SIZE >= end]
    assert len(wide) > 0 and len(eight) > 0 and len(four) > 0  # the block has all kinds
    for r in (a, b):
        np.testing.assert_array_equal(r[7], np.array(eight))
        np.testing.assert_array_equal(r[8], np.array(four))
        np.testing.assert_array_equal(r[9], np.array(wide))


def test_plain_path_lists_no_density_groups(device):
    # The plain path's order copy lists no groups (the lane path's variant does): the same
    # GridList and ParticlePoolSorted, no groups.
    sims = {path: make(device, sph_path=path) for path in ("plain", "lanes")}
    for sim in sims.values():
        sim.set_particles(*block(sim, 500, seed=11))
        sim.run_stages(["grid_particle_divide", "sort_grid", "grid_particle_find_start"])
    c = sims["plain"].read_counters()
    assert c["groups"] == c["four_groups"] == c["wide_groups"] == 0
    assert sum(len(x) for x in group_lists(sims["lanes"])) > 50
    for name, dtype in (("grid_values", np.uint32), ("sorted", SORTED_DTYPE)):
        a, b = (s.read_buffer(name, dtype, 500) for s in sims.values())
        np.testing.assert_array_equal(a, b)
