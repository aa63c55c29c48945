"""The simulation's compute kernels: which WGSL file and entry point, which variables each
binds (``bindings.py``), and the pipelines and bind groups made from them.

A kernel is the entry point of its name unless it says otherwise; a variant of an entry point
(the lane path's four-lane density pipeline) has its own override constants and binds some of
its variables to other buffers. The lane path's kernels are in its own table
(``lanes.KERNELS``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import wgpu

from .. import gpu
from .bindings import entries
from .layout import DISPATCH_ARGS_DTYPE, MAX_GROUPS_X, SIM_WORKGROUP


@dataclass(frozen=True)
class Kernel:
    file: str
    variables: tuple[str, ...]
    entry: str | None = None
    constants: dict = field(default_factory=dict)
    rebind: dict = field(default_factory=dict)


_GRID_WRITE = ("u", "pool", "released")
#: What the force passes write: the integrated particle into its slot.
INTEGRATE = ("pool", "grid_values", "released", "spheres")

KERNELS: dict[str, Kernel] = {
    # Emission (wgsl/sim/emit.wgsl).
    "emit_reserve": Kernel("sim/emit.wgsl", ("u", "counters", "pool_args")),
    "emit_particle": Kernel("sim/emit.wgsl", ("u", "pool", "dead_list", "counters",
                                              "emit_points", "emitters")),
    # The grid fitted to the particles, before either build (wgsl/sim/grid/bounds.wgsl).
    "grid_bounds": Kernel("sim/grid/bounds.wgsl", ("u", "pool", "fit")),
    "grid_fit": Kernel("sim/grid/bounds.wgsl", ("u", "fit")),
    # The counting grid build (wgsl/sim/grid/counting.wgsl).
    "grid_count_divide": Kernel("sim/grid/counting.wgsl", (*_GRID_WRITE, "cell_counts",
                                                           "slot_cell")),
    "grid_scatter": Kernel("sim/grid/counting.wgsl", ("u", "grid_keys", "starts", "slot_cell",
                                                      "unordered")),
    # The report's bitonic grid build (wgsl/sim/grid/bitonic.wgsl, around sort.wgsl).
    "grid_particle_divide": Kernel("sim/grid/bitonic.wgsl", (*_GRID_WRITE, "grid_keys",
                                                             "grid_values", "counters")),
    "grid_particle_find_start": Kernel("sim/grid/bitonic.wgsl", ("u", "grid_keys", "starts",
                                                                 "counters")),
    # Both builds end here on the plain path (wgsl/sim/grid/order_copy.wgsl).
    "grid_order_copy": Kernel("sim/grid/order_copy.wgsl", (
        "u", "pool", "sorted", "grid_keys", "grid_values", "starts", "counters", "unordered")),
    "grid_dispatch_args": Kernel("sim/grid/order_copy.wgsl", ("counters", "args_out")),
    # The plain SPH path (wgsl/sim/sph): a particle an invocation.
    "density": Kernel("sim/sph/density.wgsl", ("u", "sorted", "starts", "args")),
    "force_and_integrate": Kernel("sim/sph/force.wgsl", ("u", "sorted", "starts", "args",
                                                         *INTEGRATE)),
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


def args_buffer(device, label: str):
    """Indirect dispatch arguments written on the GPU (DispatchArgs)."""
    return gpu.storage_buffer(device, DISPATCH_ARGS_DTYPE.itemsize, label=label,
                              extra_usage=wgpu.BufferUsage.INDIRECT)


class KernelSet:
    """Pipelines and bind groups of the named kernels of ``table`` over ``buffers`` (name ->
    GPUBuffer), with the override constants ``constants`` shared by all."""

    def __init__(self, device, buffers: dict, names, constants: dict,
                 table: dict[str, Kernel] = KERNELS):
        self.buffers = buffers
        self._made = {}
        for name in names:
            kernel = table[name]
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
