"""The simulation's compute kernels: which WGSL file and entry point, which variables each
binds (``bindings.py``), and the pipelines and bind groups made from them.

A kernel is the entry point of its name unless it says otherwise; a variant of an entry point
(the four-lane density pipeline) has its own override constants and binds some of its
variables to other buffers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import gpu
from .bindings import entries
from .layout import MAX_GROUPS_X, SIM_WORKGROUP


@dataclass(frozen=True)
class Kernel:
    file: str
    variables: tuple[str, ...]
    entry: str | None = None
    constants: dict = field(default_factory=dict)
    rebind: dict = field(default_factory=dict)


_GRID_WRITE = ("u", "pool", "released")
_LANES_DENSITY = ("u", "sorted", "starts", "neighbours", "groups", "group_args", "list_refs",
                  "counters", "dense_groups")
_INTEGRATE = ("pool", "grid_values", "released", "spheres")

KERNELS: dict[str, Kernel] = {
    # Emission (wgsl/sim/emit.wgsl).
    "emit_reserve": Kernel("sim/emit.wgsl", ("u", "counters", "pool_args")),
    "emit_particle": Kernel("sim/emit.wgsl", ("u", "pool", "dead_list", "counters",
                                              "emit_points", "emitters")),
    # The counting grid build (wgsl/sim/grid/counting.wgsl).
    "grid_count_divide": Kernel("sim/grid/counting.wgsl", (*_GRID_WRITE, "cell_counts",
                                                           "slot_cell")),
    "grid_scatter": Kernel("sim/grid/counting.wgsl", ("u", "grid_keys", "starts", "slot_cell",
                                                      "unordered")),
    # The seed's bitonic grid build (wgsl/sim/grid/bitonic.wgsl, around sort.wgsl).
    "grid_particle_divide": Kernel("sim/grid/bitonic.wgsl", (*_GRID_WRITE, "grid_keys",
                                                             "grid_values", "counters")),
    "grid_particle_find_start": Kernel("sim/grid/bitonic.wgsl", ("grid_keys", "starts",
                                                                 "counters")),
    # Both builds end here (wgsl/sim/grid/order_copy.wgsl).
    "grid_order_copy": Kernel("sim/grid/order_copy.wgsl", (
        "u", "pool", "sorted", "grid_keys", "grid_values", "starts", "counters", "unordered",
        "groups")),
    "group_dispatch_args": Kernel("sim/grid/order_copy.wgsl", (
        "counters", "args_out", "group_args_out", "wide_args_out", "four_args_out")),
    # The plain SPH path (wgsl/sim/sph): a particle an invocation.
    "density": Kernel("sim/sph/density.wgsl", ("u", "sorted", "starts", "args")),
    "force_and_integrate": Kernel("sim/sph/force.wgsl", ("u", "sorted", "starts", "args",
                                                         *_INTEGRATE)),
    # The lane path (wgsl/sim/sph/lanes): density groups of up to eight, a neighbour list.
    "simulate_particle_density": Kernel("sim/sph/lanes/density.wgsl", _LANES_DENSITY),
    "simulate_particle_density_four": Kernel(
        "sim/sph/lanes/density.wgsl", _LANES_DENSITY, entry="simulate_particle_density",
        constants={"FOUR_LANES": True}, rebind={"group_args": "four_args"}),
    "simulate_particle_density_wide": Kernel("sim/sph/lanes/density.wgsl", (
        "u", "sorted", "starts", "groups", "wide_args", "list_refs", "counters",
        "dense_groups")),
    "simulate_particle": Kernel("sim/sph/lanes/force.wgsl", (
        "u", "sorted", "args", "neighbours", "list_refs", *_INTEGRATE)),
    "dense_dispatch_args": Kernel("sim/sph/lanes/force.wgsl", ("counters", "dense_args_out")),
    "simulate_particle_groups": Kernel("sim/sph/lanes/force.wgsl", (
        "u", "sorted", "starts", "dense_groups", "dense_args", *_INTEGRATE)),
    # The end of every step: released slots back to DeadList, in slot order.
    "dead_return": Kernel("sim/dead.wgsl", ("dead_list", "counters", "released")),
}


def dispatch_size(count: int) -> tuple[int, int, int]:
    """Workgroups covering ``count`` invocations, folded into y past WebGPU's 65535 per axis
    (the shaders' ``linear_index`` unfolds it)."""
    groups = -(-count // SIM_WORKGROUP)
    if groups <= MAX_GROUPS_X:
        return (groups, 1, 1)
    return (MAX_GROUPS_X, -(-groups // MAX_GROUPS_X), 1)


class KernelSet:
    """Pipelines and bind groups of the named kernels over ``buffers`` (name -> GPUBuffer),
    with the override constants ``constants`` shared by all."""

    def __init__(self, device, buffers: dict, names, constants: dict):
        self.buffers = buffers
        self._made = {}
        for name in names:
            kernel = KERNELS[name]
            pipeline = gpu.compute_pipeline(device, kernel.file, kernel.entry or name,
                                            {**constants, **kernel.constants})
            group = gpu.bind_group(device, pipeline,
                                   entries(kernel.variables, buffers, kernel.rebind))
            self._made[name] = (pipeline, group)

    def __contains__(self, name: str) -> bool:
        return name in self._made

    def dispatch(self, rec: gpu.PassRecorder, name: str, groups=None,
                 indirect: str | None = None) -> None:
        """Kernel ``name`` over ``groups`` (x, y, z) workgroups, or indirectly over the
        DispatchArgs in buffer ``indirect``."""
        pipeline, group = self._made[name]
        args = (self.buffers[indirect], 0) if indirect else None
        rec.dispatch(name, pipeline, group, groups, args)
