"""The grid fitted to the particles each step (wgsl/sim/grid/bounds.wgsl) and the walls as
scenery: the grid covers the particles with a cell to spare and nothing more, coarsens exactly
where they spread beyond its table, and the sums stay the float64 reference's; each face is a
wall only where SimParams.walls has one, and particles are released beyond release_distance
or once their smoke has thinned away."""

import numpy as np
import pytest
import sph_reference as ref
from simcase import PATHS, block, by_slot, make

from pywgsmoke.sim import layout
from pywgsmoke.sim.params import FACES, WALL_FACES, SimParams


def lattice_cells(pos, p: SimParams, cell: float) -> np.ndarray:
    return np.floor((pos.astype(np.float64) - np.asarray(p.domain_min)) / cell).astype(int)


def test_grid_frame_is_the_first_fields_of_the_uniforms():
    # grid_fit's frame is copied over SimUniforms' first bytes: the same fields, same offsets.
    frame = layout.GRID_FRAME_DTYPE
    fields = layout.SIM_UNIFORMS_DTYPE.fields
    for name in frame.names:
        assert fields[name][1] == frame.fields[name][1], name
        assert fields[name][0] == frame.fields[name][0], name
    assert layout.GRID_FIT_DTYPE.fields["frame"][0] == frame


@pytest.mark.parametrize("grid_sort", ["counting", "bitonic"])
def test_grid_covers_the_particles_with_a_cell_to_spare(device, grid_sort):
    sim = make(device, grid_sort=grid_sort)
    p = sim.params
    pos, vel, life = block(sim, 300, seed=4)
    pos[:3] = [[-0.55, 0.02, 0.4], [0.5, 1.45, -0.55], [0.1, 0.3, 0.58]]
    sim.set_particles(pos, vel, life)
    sim.run_stages(["grid_particle_divide"])
    grid = sim.read_grid()
    assert grid.coarsening == 1 and grid.cell_size == pytest.approx(p.cell_size)
    cells = lattice_cells(pos, p, p.cell_size)
    lo, hi = cells.min(axis=0), cells.max(axis=0)
    want_lo = lo - 1
    want_lo[0] -= want_lo[0] & 1  # the first x cell even (the lane path's cell pairs)
    np.testing.assert_array_equal(grid.lo, want_lo)
    np.testing.assert_array_equal(grid.dims, hi + 1 - want_lo + 1)
    assert grid.num_cells == np.prod(grid.dims)
    np.testing.assert_allclose(grid.origin, np.asarray(p.domain_min) + want_lo * p.cell_size,
                               rtol=0, atol=1e-6)


def test_grid_size_follows_the_particles_not_the_scene(device):
    # The same small cluster in the report's box and in a scene of 40 x 20 x 40 m: grids of
    # the same size (up to a cell, two in x: each lattice starts at its box's corner), and far
    # fewer cells than either box holds.
    grids = []
    for box in (((-0.6, 0.0, -0.6), (0.6, 1.5, 0.6)), ((-20.0, 0.0, -20.0), (20.0, 20.0, 20.0))):
        sim = make(device, domain_min=box[0], domain_max=box[1])
        pos, vel, life = block(sim, 200, seed=2)
        pos = pos - np.add(*box) / 2 + np.array([0.0, 0.7, 0.0], np.float32)
        sim.set_particles(pos, vel, life)
        sim.run_stages(["grid_particle_divide"])
        grids.append(sim.read_grid())
    small, large = grids
    assert (np.abs(np.subtract(small.dims, large.dims)) <= (2, 1, 1)).all()
    assert max(small.num_cells, large.num_cells) < 1000
    assert small.coarsening == large.coarsening == 1


def spread_pair(sim, n=300, seed=6):
    """Two blocks of particles at opposite corners of the box, a cluster inside each, so the
    finest grid over both needs more cells than the table holds."""
    p = sim.params
    pos, vel, life = block(sim, n, seed=seed)
    center = np.add(p.domain_min, p.domain_max) / 2
    pos = pos - center
    half = n // 2
    pos[:half] += np.asarray(p.domain_min) + 0.3
    pos[half:] += np.asarray(p.domain_max) - 0.3
    return pos.astype(np.float32), vel, life


@pytest.mark.parametrize("path", PATHS)
def test_a_coarsened_grid_gives_the_reference_sums(device, path):
    # 12 x 6 x 12 m at h = 0.06 m is 200 x 100 x 200 finest cells over the two corners, more
    # than the table's MIN_CELLS: the grid takes cells of several h, and every pair within h is
    # still found (the search reaches a cell each side, each cell at least h wide).
    sim = make(device, sph_path=path, domain_min=(-6.0, 0.0, -6.0), domain_max=(6.0, 6.0, 6.0),
               clamp_pressure=False)
    p = sim.params
    pos, vel, life = spread_pair(sim)
    sim.set_particles(pos, vel, life)
    dt = 1e-4
    sim.step(dt=dt)
    grid = sim.read_grid()
    assert grid.coarsening > 1 and grid.num_cells <= p.max_cells
    assert grid.cell_size == pytest.approx(grid.coarsening * p.cell_size)
    got = by_slot(sim.read_particles())
    rho = ref.density(pos, p)
    np.testing.assert_allclose(got["density"], rho, rtol=2e-5)
    force = ref.internal_force(pos, vel, rho, ref.pressure(rho, p), p)
    np.testing.assert_allclose(got["force"], force, rtol=0, atol=2e-4 * np.abs(force).max())


def test_coarsening_is_the_smallest_that_fits(device):
    sim = make(device, domain_min=(-6.0, 0.0, -6.0), domain_max=(6.0, 6.0, 6.0))
    p = sim.params
    pos, vel, life = spread_pair(sim)
    sim.set_particles(pos, vel, life)
    sim.run_stages(["grid_particle_divide"])
    grid = sim.read_grid()
    cells = lattice_cells(pos, p, p.cell_size)
    lo, hi = cells.min(axis=0), cells.max(axis=0)

    def dims_at(s):
        first = np.floor_divide(lo, s) - 1
        first[0] -= first[0] & 1
        return np.floor_divide(hi, s) + 1 - first + 1

    s = grid.coarsening
    np.testing.assert_array_equal(grid.dims, dims_at(s))
    assert np.prod(dims_at(s)) <= p.max_cells < np.prod(dims_at(s - 1))


def test_closed_box_grid_is_the_boxes_own(device):
    # The report's closed box with particles in its corners: the fitted grid starts a cell
    # (two in x) before the box's and so indexes every particle by the cell a grid over the
    # whole box would, shifted by a whole number of cells.
    sim = make(device)
    p = sim.params
    pos, vel, life = block(sim, 200, seed=3)
    pos[:2] = [p.domain_min, np.asarray(p.domain_max) - 1e-4]
    sim.set_particles(pos.astype(np.float32), vel, life)
    sim.run_stages(["grid_particle_divide"])
    grid = sim.read_grid()
    assert grid.lo == (-2, -1, -1)
    box = np.ceil((np.asarray(p.domain_max) - p.domain_min) / p.cell_size).astype(int)
    np.testing.assert_array_equal(grid.dims, box + (3, 2, 2))


def throw_at_faces(sim, speed=1.0):
    """A particle 2 cm inside each face's middle moving toward it at ``speed`` m/s: FACES order."""
    p = sim.params
    lo, hi = np.asarray(p.domain_min), np.asarray(p.domain_max)
    center = (lo + hi) / 2
    pos, vel = [], []
    for k in range(6):
        axis, side = divmod(k, 2)
        x = center.copy()
        x[axis] = (hi if side else lo)[axis] + (-0.02 if side else 0.02)
        v = np.zeros(3)
        v[axis] = speed if side else -speed
        pos.append(x)
        vel.append(v)
    return np.array(pos, np.float32), np.array(vel, np.float32)


@pytest.mark.parametrize("walls", ["box", "open-top", "floor-back", "floor", "none"])
def test_each_face_is_a_wall_only_where_the_scene_has_one(device, walls):
    sim = make(device, walls=walls, release_distance=0.5, buoyancy=0.0, max_particles=64)
    p = sim.params
    pos, vel = throw_at_faces(sim)
    sim.set_particles(pos, vel, np.full(6, 10.0))
    for _ in range(10):
        sim.step(dt=0.005)  # 5 cm at 1 m/s: through the face or back off it
    s = by_slot(sim.read_particles())
    assert len(s["index"]) == 6  # nothing released within the release distance
    lo, hi = np.asarray(p.domain_min), np.asarray(p.domain_max)
    for k, face in enumerate(FACES):
        axis, side = divmod(k, 2)
        x = s["position"][k, axis]
        inside = lo[axis] <= x <= hi[axis]
        assert inside == (face in WALL_FACES[walls]), (walls, face, x)


def test_particles_beyond_the_release_distance_are_released(device):
    sim = make(device, walls="floor", release_distance=0.1, buoyancy=0.0, max_particles=64)
    p = sim.params
    pos, vel = throw_at_faces(sim, speed=4.0)
    sim.set_particles(pos, vel, np.full(6, 10.0))
    for _ in range(4):
        sim.step(dt=0.005)  # 8 cm: every open face's particle inside the release region
    assert sorted(sim.read_particles().index.tolist()) == list(range(6))
    for _ in range(4):
        sim.step(dt=0.005)  # 16 cm: beyond it
    assert sim.read_particles().index.tolist() == [FACES.index("floor")]
    assert int(sim.read_counters()["killed"]) == 5
    np.testing.assert_allclose(p.release_max, np.asarray(p.domain_max) + 0.1)
    np.testing.assert_allclose(p.release_min, np.asarray(p.domain_min) - [0.1, 0.0, 0.1])


def test_thinned_smoke_is_released(device):
    sim = make(device, smoke_release=0.5, dissipation=10.0, walls="floor")
    pos, vel, life = block(sim, 50, seed=1)
    sim.set_particles(pos, vel, life)
    # s = exp(-10 t) falls below 0.5 after 69 ms: thirteen steps of 5 ms keep every particle,
    # the fourteenth releases them all.
    for _ in range(13):
        sim.step(dt=0.005)
    assert len(sim.read_particles()) == 50
    sim.step(dt=0.005)
    assert len(sim.read_particles()) == 0
    assert int(sim.read_counters()["killed"]) == 50


def test_a_long_thin_spread_coarsens_enough(device):
    # Two particles 19.8 km apart along x at h = 2 cm (the release region holds a million
    # cells of h, nearly MAX_SPAN_CELLS): a grid of 990,000 finest cells in x and a few in y
    # and z needs cells of about 140 h to fit the table's 65,536; every cell index stays
    # inside it. (A guess from the span's volume, its cube root, is 20 times too fine here.)
    sim = make(device, walls="none", release_distance=10_000.0, smoothing_radius=0.02,
               max_particles=64)
    p = sim.params
    pos = np.array([[-9_900.0, 0.5, 0.0], [9_900.0, 0.5, 0.0], [0.0, 0.5, 0.0],
                    [0.005, 0.5, 0.0]], np.float32)
    sim.set_particles(pos, np.zeros((4, 3)), np.ones(4))
    sim.step(dt=1e-4)
    grid = sim.read_grid()
    assert grid.num_cells <= p.max_cells
    assert grid.coarsening > 100
    assert grid.dims[0] * 3 * 3 > p.max_cells / 2  # the smallest that fits, about
    assert len(sim.read_particles()) == 4
    # The near pair still sees each other: each has its neighbour in its density.
    s = by_slot(sim.read_particles())
    rho_pair = ref.density(pos[2:], p)
    np.testing.assert_allclose(s["density"][2:], rho_pair, rtol=2e-5)
