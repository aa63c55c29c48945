"""The lane path (wgsl/sim/sph/lanes): density groups of up to eight particles of a cell (or a
pair of cells) in the vec4 lanes of one invocation, which list their neighbours for the force
pass. Every candidate load then serves up to eight particles, which is what CPU adapters
(llvmpipe) pay for: there it halves the step.

Its buffers, kernels, switches and the sizes of its neighbour list are all here: the grid
build ends in this path's variant of grid_order_copy, which lists the density groups
(``sim/sph/lanes/order_copy.wgsl``), and the step starts by emptying those lists.

The neighbour list (``lanes/search.wgsl``) is kept per density group in LIST_SLOTS vec4 of u32
a particle from the group's first sorted index f on: a group of two to four has up to
NEIGHBOUR_ENTRIES slots (the last a spare, so one fewer windows fit), each a window of
LIST_WINDOW candidates: (first sorted index, lane 0 | lane 1 << 16, first, lane 2 | lane 3 <<
16), one neighbour bit per candidate and lane; a group of five to eight has up to
EIGHT_LANE_ENTRIES slots of two such vec4 (lanes 0-3, then 4-7); a particle alone in its group
has up to NEIGHBOUR_ENTRIES entries (first, bits), two to a vec4. Per sorted particle its
reference into the list, a vec2 of u32 (buffer "list_refs"): (LIST_SLOTS * f, count | lane << 8
| alone << 11 | eight lanes << 12 | slots << 16), LIST_OVERFLOW in the second when the list did
not fit and the force pass searches the grid.
"""

from __future__ import annotations

from .. import gpu
from ..gpu.hoststruct import Const, wgsl_text
from .kernels import INTEGRATE, Kernel, KernelSet, args_buffer
from .layout import counters_offset

#: Particles in one vec4 of a density group's lanes; a group has two, up to eight particles
#: of a cell or of a pair of x-neighbour cells (lanes/groups.wgsl).
GROUP_SIZE = 4
#: Slots a group has in the neighbour list: a row of cells within reach gives one slot per
#: LIST_WINDOW candidates that hold a neighbour, and with one cell per h a group sees about 9
#: rows. The last is a spare that the branch-free writes dump into.
NEIGHBOUR_ENTRIES = 12
#: Candidates a slot's neighbour bits stand for.
LIST_WINDOW = 16
#: Slots of a group of more than four particles: two vec4 each, lanes 0-3 then 4-7, in the
#: 6 x 5 or more vec4 of its members' room.
EIGHT_LANE_ENTRIES = 15
#: vec4 of the list a particle: a group of two or more needs NEIGHBOUR_ENTRIES (12 <= 6 * 2), a
#: particle alone NEIGHBOUR_ENTRIES vec2, so every group fits in its members' room.
LIST_SLOTS = 6
#: A list reference's second word when the list did not fit.
LIST_OVERFLOW = 0xFFFFFFFF


def lanes_wgsl() -> str:
    """``gen/lanes.wgsl``: the density groups' and the neighbour list's sizes."""
    return wgsl_text(
        Const("GROUP_SIZE", GROUP_SIZE, doc="Particles of a density group's vec4 of lanes."),
        Const("NEIGHBOUR_ENTRIES", NEIGHBOUR_ENTRIES, doc="Slots of a group in the neighbour "
              "list, the last a spare."),
        Const("LIST_WINDOW", LIST_WINDOW, doc="Candidates a slot's bits stand for."),
        Const("EIGHT_LANE_ENTRIES", EIGHT_LANE_ENTRIES, doc="Slots of a group of more than "
              "GROUP_SIZE (two vec4 each)."),
        Const("LIST_SLOTS", LIST_SLOTS, doc="vec4 of the neighbour list a particle."),
        Const("LIST_OVERFLOW", LIST_OVERFLOW, doc="A list reference's .y when the list did "
              "not fit."),
    )


_DENSITY = ("u", "sorted", "starts", "neighbours", "groups", "group_args", "list_refs",
            "counters", "dense_groups")

KERNELS: dict[str, Kernel] = {
    # The grid build's end, listing the density groups (wgsl/sim/sph/lanes/order_copy.wgsl).
    "grid_order_copy": Kernel("sim/sph/lanes/order_copy.wgsl", (
        "u", "pool", "sorted", "grid_keys", "grid_values", "starts", "counters", "unordered",
        "groups"), entry="grid_order_copy_groups"),
    "group_dispatch_args": Kernel("sim/sph/lanes/order_copy.wgsl", (
        "counters", "args_out", "group_args_out", "wide_args_out", "four_args_out")),
    # Density over the groups (wgsl/sim/sph/lanes/density.wgsl).
    "simulate_particle_density": Kernel("sim/sph/lanes/density.wgsl", _DENSITY),
    "simulate_particle_density_four": Kernel(
        "sim/sph/lanes/density.wgsl", _DENSITY, entry="simulate_particle_density",
        constants={"FOUR_LANES": True}, rebind={"group_args": "four_args"}),
    "simulate_particle_density_wide": Kernel("sim/sph/lanes/density.wgsl", (
        "u", "sorted", "starts", "groups", "wide_args", "list_refs", "counters",
        "dense_groups")),
    # Force and integration over the lists, then by grid search (wgsl/sim/sph/lanes/force.wgsl).
    "simulate_particle": Kernel("sim/sph/lanes/force.wgsl", (
        "u", "sorted", "args", "neighbours", "list_refs", *INTEGRATE)),
    "dense_dispatch_args": Kernel("sim/sph/lanes/force.wgsl", ("counters", "dense_args_out")),
    "simulate_particle_groups": Kernel("sim/sph/lanes/force.wgsl", (
        "u", "sorted", "starts", "dense_groups", "dense_args", *INTEGRATE)),
}


class LanePath:
    """Density groups in vec4 lanes with a neighbour list; adds its buffers to
    ``sim.buffers``."""

    name = "lanes"
    kernel_names = tuple(KERNELS)

    def __init__(self, sim):
        self.sim = sim
        dev, n, p = sim.device, sim.capacity, sim.params
        limits = dev.limits
        list_bytes = 16 * LIST_SLOTS * n
        fits = list_bytes <= min(
            limits["max-storage-buffer-binding-size"], limits["max-buffer-size"])
        #: The force pass reads a neighbour list written by the density pass, when the list
        #: fits the device's buffer limit (LIST_SLOTS vec4 a particle); otherwise it
        #: searches the grid again. Same sums either way.
        self.neighbour_list = p.neighbour_list and fits
        b = sim.buffers
        b["neighbours"] = gpu.storage_buffer(
            dev, list_bytes if self.neighbour_list else 16, label="Neighbours")
        # Density groups in three lists: n entries for the groups of more than GROUP_SIZE
        # from the front and the others from the back, then n / 4 for the wide groups (enough
        # for cells of wide_cell >= 2 GROUP_SIZE particles).
        b["groups"] = gpu.storage_buffer(dev, 4 * (n + -(-n // 4)), label="DensityGroups")
        # Per sorted particle, its reference into the neighbour list (the density pass
        # writes it, the force pass reads it).
        b["list_refs"] = gpu.storage_buffer(dev, 8 * n, label="NeighbourListRefs")
        # The density groups whose list did not fit, and the dispatches over them.
        b["dense_groups"] = gpu.storage_buffer(dev, 4 * n, label="DenseGroups")
        for name, label in (("dense_args", "DenseGroups.args"),
                            ("wide_args", "DensityGroups.wide_args"),
                            ("group_args", "DensityGroups.args"),
                            ("four_args", "DensityGroups.four_args")):
            b[name] = args_buffer(dev, label)
        self.kernels = None

    def make_kernels(self, constants: dict) -> None:
        """The path's pipelines, with the simulation's switches ``constants`` and its own."""
        own = {"NEIGHBOUR_LIST": self.neighbour_list, "WIDE_CELL": self.sim.params.wide_cell}
        self.kernels = KernelSet(self.sim.device, self.sim.buffers, self.kernel_names,
                                 {**constants, **own}, KERNELS)

    def begin(self, rec) -> None:
        """The step's lists of density groups start empty (Counters, from `groups` on)."""
        rec.clear_buffer(self.sim.buffers["counters"], counters_offset("groups"), 16)

    def order_cells(self, rec) -> None:
        """The grid build's end: each cell in slot order, the density groups listed, the
        dispatches over the particles and the groups sized."""
        self.kernels.dispatch(rec, "grid_order_copy", indirect="pool_args")
        self.kernels.dispatch(rec, "group_dispatch_args", (1, 1, 1))

    def density(self, rec) -> None:
        # The three kinds of density group grid_order_copy listed: more than four, at most
        # four (their own pipeline, one vec4 of lanes), and the wide groups of dense cells.
        k = self.kernels
        k.dispatch(rec, "simulate_particle_density", indirect="group_args")
        k.dispatch(rec, "simulate_particle_density_four", indirect="four_args")
        k.dispatch(rec, "simulate_particle_density_wide", indirect="wide_args")

    def force_and_integrate(self, rec) -> None:
        # Over the neighbour lists, then by grid search for the groups whose list did not fit.
        k = self.kernels
        k.dispatch(rec, "simulate_particle", indirect="args")
        k.dispatch(rec, "dense_dispatch_args", (1, 1, 1))
        k.dispatch(rec, "simulate_particle_groups", indirect="dense_args")
