"""The uniform grid, rebuilt every step (the report's stages 2-4): two builds, one result.

- :class:`CountingGrid` (the default): an atomic count per cell that also hands each particle
  its rank in the cell, an exclusive prefix sum over the cells (the StartIndexList), a scatter
  to start + rank. O(n + cells).
- :class:`BitonicGrid`: the report's way: each particle's cell appended to the GridList, the
  GridList sorted by cell (``gpu.sort.BitonicSorter``), the start of each cell found.

Both end in the SPH path's ``order_cells`` (grid_order_copy), which orders each cell by slot
and copies the particles into ParticlePoolSorted in that order, so the GridList,
StartIndexList and ParticlePoolSorted come out identical whichever build ran, every run, and
sizes the SPH passes' indirect dispatches. The passes over particles run over the slots in use
(``pool_args``, Counters.high_water) and stop at Counters.grid.
"""

from __future__ import annotations

from .layout import GRID_FIT_DTYPE, GRID_FRAME_DTYPE, counters_offset

#: Where grid_fit's GridFrame is in the GridFit buffer, and its size.
FRAME_OFFSET = GRID_FIT_DTYPE.fields["frame"][1]
FRAME_BYTES = GRID_FRAME_DTYPE.itemsize


class _Grid:
    kernel_names: tuple[str, ...] = ()

    def __init__(self, sim):
        self.sim = sim

    def build(self, rec) -> None:
        """The whole build: divide (after fitting the grid), sort, find_start."""
        self.divide(rec)
        self.sort(rec)
        self.find_start(rec)

    def fit(self, rec) -> None:
        """The grid fitted to the particles (wgsl/sim/grid/bounds.wgsl; the bounds were reset
        when the step was submitted), into SimUniforms' GridFrame for every pass after."""
        sim = self.sim
        sim.kernels.dispatch(rec, "grid_bounds", indirect="pool_args")
        sim.kernels.dispatch(rec, "grid_fit", (1, 1, 1))
        rec.copy_buffer_to_buffer(sim.buffers["grid_fit"], FRAME_OFFSET,
                                  sim.buffers["uniforms"], 0, FRAME_BYTES)


class CountingGrid(_Grid):
    """Counting-sort build (wgsl/sim/grid/counting.wgsl, scan.wgsl)."""

    kernel_names = ("grid_bounds", "grid_fit", "grid_count_divide", "grid_scatter")

    def divide(self, rec) -> None:
        self.fit(rec)
        sim = self.sim
        # The scan runs over this step's cells and the one after them (always empty), so
        # its last entry is the count: the StartIndexList whole.
        sim.scan.count_from(rec, sim.buffers["grid_fit"], GRID_FIT_DTYPE.fields["scan_count"][1])
        rec.clear_buffer(sim.buffers["cell_counts"])
        sim.kernels.dispatch(rec, "grid_count_divide", indirect="pool_args")

    def sort(self, rec) -> None:
        sim = self.sim
        sim.scan.encode(rec)
        # The scan is the StartIndexList already; its total is the count of particles in the
        # grid.
        total, offset = sim.scan.total
        rec.copy_buffer_to_buffer(total, offset, sim.buffers["counters"],
                                  counters_offset("grid"), 4)

    def find_start(self, rec) -> None:
        # The prefix sum is the StartIndexList; the scatter writes the GridList (its values
        # where grid_order_copy reads them).
        self.sim.kernels.dispatch(rec, "grid_scatter", indirect="pool_args")
        self.sim.sph.order_cells(rec)


class BitonicGrid(_Grid):
    """The report's build (wgsl/sim/grid/bitonic.wgsl around sort.wgsl)."""

    kernel_names = ("grid_bounds", "grid_fit", "grid_particle_divide",
                    "grid_particle_find_start")

    def divide(self, rec) -> None:
        self.fit(rec)
        rec.clear_buffer(self.sim.buffers["counters"], counters_offset("grid"), 4)
        self.sim.kernels.dispatch(rec, "grid_particle_divide", indirect="pool_args")

    def sort(self, rec) -> None:
        sim = self.sim
        sim.sorter.encode(rec, sim.buffers["grid_keys"], sim.buffers["grid_values"],
                          (sim.buffers["counters"], counters_offset("grid")))

    def find_start(self, rec) -> None:
        sim = self.sim
        rec.clear_buffer(sim.buffers["cell_starts"])
        sim.kernels.dispatch(rec, "grid_particle_find_start", indirect="pool_args")
        # grid_order_copy orders each cell from the values in `unordered`.
        rec.copy_buffer_to_buffer(sim.buffers["grid_values"], 0, sim.buffers["unordered"], 0,
                                  4 * sim.capacity)
        self.sim.sph.order_cells(rec)


GRIDS = {"counting": CountingGrid, "bitonic": BitonicGrid}
