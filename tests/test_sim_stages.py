"""Each simulation stage on a small input against the float64 numpy reference."""

import numpy as np
import pytest
import sph_reference as ref
from groups import group_ranges

from pywgsmoke import SimParams, Simulation
from pywgsmoke.sim.layout import (
    DISPATCH_ARGS_DTYPE,
    PARTICLE_DTYPE,
    SIM_WORKGROUP,
    SORTED_DTYPE,
    counters_offset,
)

QUIET = dict(emit_rate=0.0, spheres=())  # no emission, no obstacles


def make(device, **kw):
    """A Simulation on the lane path unless ``sph_path`` says otherwise (``wide_cell``: cells
    of that many particles or more get the wide density groups; a huge value turns them
    off)."""
    params = SimParams(**{"max_particles": 1024, "sph_path": "lanes", **QUIET, **kw})
    return Simulation(params, device=device)


NO_WIDE = 1 << 30


def dense_groups_of(sim) -> tuple[np.ndarray, int]:
    """(the first sorted index of every density group, narrow then wide; how many of them
    went to the force pass's grid search)."""
    eight, four, wide = group_lists(sim)
    return np.concatenate([eight, four, wide]), int(sim.read_counters()["dense_groups"])


def group_lists(sim) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The density groups' three lists (grid.wgsl: grid_order_copy), each sorted: the groups
    of more than GROUP_SIZE, those of at most GROUP_SIZE, the wide ones."""
    c = sim.read_counters()
    n = sim.capacity
    listed = sim.read_buffer("groups", np.uint32)
    return (np.sort(listed[:int(c["groups"])]), np.sort(listed[n - int(c["four_groups"]):n]),
            np.sort(listed[n:n + int(c["wide_groups"])]))


def block(sim, n=400, seed=1, speed=0.05):
    center = np.add(sim.params.domain_min, sim.params.domain_max) / 2
    pos = ref.random_block(n, sim.params, center, seed)
    rng = np.random.default_rng(seed + 100)
    vel = (rng.standard_normal((n, 3)) * speed).astype(np.float32)
    life = np.full(n, 10.0, np.float32)
    return pos, vel, life


# ---------------------------------------------------------------------------------------------
# grid_particle_divide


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
    want = sorted(zip(slots.tolist(), ref.cell_index(pos[slots], p).tolist()))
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


# ---------------------------------------------------------------------------------------------
# grid_particle_find_start (on a hand-made sorted GridList, independent of the sort)


def test_find_start_ranges_and_sorted_copy(device):
    sim = make(device, max_particles=32, grid_sort="bitonic")
    p = sim.params
    rng = np.random.default_rng(3)
    n = 20
    pool = np.zeros(sim.capacity, PARTICLE_DTYPE)
    pool["position"][:n] = rng.random((n, 3))
    pool["velocity"][:n] = rng.random((n, 3)) - 0.5
    pool["lifetime"][:n] = np.arange(1, n + 1)
    keys = np.sort(rng.choice([0, 5, 6, 7, 100, p.num_cells - 1], size=n)).astype(np.uint32)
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

    starts = sim.read_buffer("cell_starts", np.uint32, p.num_cells + 1)
    # Dense: an empty cell starts (and ends) where the next cell's particles start.
    all_cells = np.arange(p.num_cells)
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
    np.testing.assert_array_equal(keys, ref.cell_index(pos[values], sim.params))
    starts = sim.read_buffer("cell_starts", np.uint32, sim.params.num_cells + 1)
    all_cells = np.arange(sim.params.num_cells)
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
        cells = sim.read_buffer("cell_starts", np.uint32, sim.params.num_cells + 1)
        args = sim.read_buffer("args", DISPATCH_ARGS_DTYPE, 1)[0]
        copy = sim.read_buffer("sorted", SORTED_DTYPE, n)
        eight, four, wide = group_lists(sim)
        for name, listed in (("group_args", eight), ("four_args", four), ("wide_args", wide)):
            assert sim.read_buffer(name, DISPATCH_ARGS_DTYPE, 1)[0]["count"] == len(listed)
        results[grid_sort] = (int(c["dead"]), n, keys, cells, values, tuple(args), copy, eight,
                              four, wide)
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
    from pywgsmoke.sim.layout import GROUP_SIZE

    wide_cell = sim.params.wide_cell
    cells = list(zip(a[3][:-1], a[3][1:]))
    wide = [s for lo, hi in cells if hi - lo >= wide_cell
            for s in range(lo, hi, 2 * GROUP_SIZE)]
    firsts, ends, _ = group_ranges(np.arange(len(a[3]) - 1), a[3], sim.params.grid_dims[0],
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


# ---------------------------------------------------------------------------------------------
# density, pressure, force (one full step; they are computed from the starting positions)


@pytest.mark.parametrize("grid_sort", ["counting", "bitonic"])
@pytest.mark.parametrize("clamp", [True, False], ids=["clamped", "eq6"])
def test_density_pressure_force_against_reference(device, clamp, grid_sort):
    sim = make(device, clamp_pressure=clamp, grid_sort=grid_sort)
    pos, vel, life = block(sim, 400)
    sim.set_particles(pos, vel, life)
    sim.step(dt=1e-4)
    s = sim.read_particles()
    assert len(s) == 400
    p = sim.params
    order = np.argsort(s.index)
    rho = ref.density(pos, p)
    np.testing.assert_allclose(s.density[order], rho, rtol=2e-5)
    assert rho.mean() > 1.3 * p.rest_density  # random placement: about 62 % above rho0
    prs = ref.pressure(rho, p)
    np.testing.assert_allclose(s.pressure[order], prs, rtol=1e-4, atol=1e-5)
    if not clamp:
        assert (prs < 0).any(), "the eq. 6 case must contain negative pressures"
    force = ref.internal_force(pos, vel, rho, prs, p)
    scale = np.abs(force).max()
    assert scale > 0
    np.testing.assert_allclose(s.force[order], force, rtol=0, atol=2e-4 * scale)


def test_self_term_density_of_an_isolated_particle(device):
    sim = make(device)
    sim.set_particles(np.array([[0.0, 0.7, 0.0]]), np.zeros((1, 3)), np.ones(1))
    sim.step(dt=1e-4)
    s = sim.read_particles()
    # m W_poly6(0) = 0.3627 kg/m^3 (SPEC, "Known"): never zero.
    np.testing.assert_allclose(s.density, [0.362658], rtol=1e-4)
    np.testing.assert_allclose(s.force, 0.0, atol=1e-12)


def test_coincident_particles_get_finite_opposite_forces(device):
    sim = make(device)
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


def test_internal_forces_conserve_momentum(device):
    sim = make(device, viscosity=0.05)
    pos, vel, life = block(sim, 500, seed=7, speed=0.3)
    sim.set_particles(pos, vel, life)
    sim.step(dt=1e-4)
    s = sim.read_particles()
    acc = s.force / s.density[:, None]  # a_i = f_i / rho_i: antisymmetric pair terms
    total = np.abs(acc.astype(np.float64).sum(axis=0))
    magnitude = np.abs(acc).sum(axis=0)
    assert (magnitude > 0).all()
    assert (total < 1e-4 * magnitude).all(), (total, magnitude)


# ---------------------------------------------------------------------------------------------
# simulate_particle: buoyancy, wind, Euler, collisions, write-back, lifetime


@pytest.mark.parametrize("air_drag", [0.0, 3.0])
def test_integrate_against_reference(device, air_drag):
    sim = make(device, wind=(0.3, 0.0, -0.2), clamp_pressure=False, air_drag=air_drag)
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
    sim = make(device, open_top=True, buoyancy=0.0)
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
    changed = sim.params.replace(open_top=True, spheres=(sphere,))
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


def test_expired_particles_return_to_deadlist(device):
    sim = make(device)
    pos = np.array([[0.0, 0.5, 0.0], [0.3, 0.5, 0.3]], np.float32)
    sim.set_particles(pos, np.zeros((2, 3)), np.array([0.004, 1.0]))
    sim.step(dt=0.005)
    s = sim.read_particles()
    assert s.index.tolist() == [1]
    c = sim.read_counters()
    assert c["dead"] == sim.capacity - 1 and c["killed"] == 1
    dead = sim.read_buffer("dead_list", np.uint32, int(c["dead"]))
    assert dead[-1] == 0  # the freed slot is on top of the stack: the next one handed out


def test_released_slots_return_in_slot_order_over_a_big_pool(device):
    # 20 000 slots: 625 words of release marks, three a return invocation (dead.wgsl), with
    # deaths by lifetime (simulate_particle) and by leaving the domain (grid divide) in
    # words of every kind (none, some, all 32 marked).
    n = 20_000
    sim = make(device, max_particles=n)
    p = sim.params
    rng = np.random.default_rng(3)
    pos = rng.uniform(p.domain_min, p.domain_max, (n, 3)).astype(np.float32)
    life = np.full(n, 10.0, np.float32)
    expire = rng.random(n) < 0.2
    expire[64:96] = True  # a whole word
    expire[96:128] = False
    life[expire] = 0.001
    outside = ~expire & (rng.random(n) < 0.05)
    pos[outside, 0] = p.domain_max[0] + 1.0
    sim.set_particles(pos, np.zeros((n, 3)), life)
    sim.step(dt=0.005)
    gone = np.flatnonzero(expire | outside)
    c = sim.read_counters()
    assert c["dead"] == c["killed"] == len(gone)
    np.testing.assert_array_equal(sim.read_buffer("dead_list", np.uint32, len(gone)), gone)
    assert not sim.read_buffer("released", np.uint32).any()  # clear for the next step
    assert sorted(sim.read_particles().index.tolist()) == sorted(set(range(n)) - set(gone))
    # A second death goes on top of the stack (the next slot handed out).
    keep = int(sim.read_particles().index[10])
    state = sim.read_buffer("pool", PARTICLE_DTYPE)
    state["lifetime"][keep] = 0.001
    sim.device.queue.write_buffer(sim.buffers["pool"], 0, state.tobytes())
    sim.step(dt=0.005)
    c = sim.read_counters()
    assert c["dead"] == len(gone) + 1
    dead = sim.read_buffer("dead_list", np.uint32, int(c["dead"]))
    np.testing.assert_array_equal(dead[:-1], gone)
    assert dead[-1] == keep


@pytest.mark.parametrize("cells_per_h", [2, 3])
def test_finer_grid_gives_the_same_sums(device, cells_per_h):
    sim = make(device, cells_per_h=cells_per_h, clamp_pressure=False)
    pos, vel, life = block(sim, 400, seed=21)
    sim.set_particles(pos, vel, life)
    sim.step(dt=1e-4)
    s = sim.read_particles()
    order = np.argsort(s.index)
    p = sim.params
    rho = ref.density(pos, p)
    np.testing.assert_allclose(s.density[order], rho, rtol=2e-5)
    force = ref.internal_force(pos, vel, rho, ref.pressure(rho, p), p)
    np.testing.assert_allclose(s.force[order], force, rtol=0, atol=2e-4 * np.abs(force).max())


def test_neighbour_list_gives_the_grid_search_sums_exactly(device):
    results = []
    for listed in (True, False):
        sim = make(device, neighbour_list=listed, clamp_pressure=False)
        assert sim.neighbour_list is listed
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
    from pywgsmoke.sim.layout import (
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
    from pywgsmoke.sim.layout import LIST_SLOTS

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
    s = sim.read_particles()
    order = np.argsort(s.index)
    p = sim.params
    rho = ref.density(pos, p)
    force = ref.internal_force(pos, vel, rho, ref.pressure(rho, p), p)
    np.testing.assert_allclose(s.force[order], force, rtol=0, atol=2e-4 * np.abs(force).max())


def test_overfull_neighbour_lists_fall_back_to_the_grid(device):
    from pywgsmoke.sim.layout import LIST_OVERFLOW, LIST_WINDOW, NEIGHBOUR_ENTRIES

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
    s = sim.read_particles()
    order = np.argsort(s.index)
    rho = ref.density(pos, p)
    force = ref.internal_force(pos, vel, rho, ref.pressure(rho, p), p)
    np.testing.assert_allclose(s.force[order], force, rtol=0, atol=2e-4 * np.abs(force).max())


def test_dense_groups_beside_listed_particles(device):
    # A clump whose lists overflow beside a block whose lists fit: each particle's force comes
    # from exactly one of the two force passes, and both give the sums of the grid search (the
    # same step without a list) to the bit.
    from pywgsmoke.sim.layout import LIST_OVERFLOW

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


def test_neighbour_list_can_be_switched_live(device):
    sim = make(device, neighbour_list=False)
    pos, vel, life = block(sim, 300, seed=41)
    sim.set_particles(pos, vel, life)
    sim.step(dt=1e-4)
    off = sim.read_particles().force
    sim.set_particles(pos, vel, life)
    sim.set_params(sim.params.replace(neighbour_list=True))
    assert sim.neighbour_list and sim.buffers["neighbours"].size > 16
    sim.step(dt=1e-4)
    np.testing.assert_array_equal(sim.read_particles().force, off)
