"""The SPH passes (the report's stages 5-8): density with pressure, then force with
integration. Two paths, the same sums (SimParams.sph_path):

- :class:`PlainPath` (wgsl/sim/sph): one invocation a particle, each searching the rows of
  cells around it; the default on GPUs.
- :class:`~.lanes.LanePath` (wgsl/sim/sph/lanes): density groups in the vec4 lanes of one
  invocation, with a neighbour list; the default on CPU adapters (llvmpipe).

Both meet each particle's neighbours in the same order (the grid search's: rows, then sorted
index ascending), so they give the same particles within float rounding. A path makes its
kernels (``make_kernels``), starts the step (``begin``), ends the grid build
(``order_cells``: grid_order_copy, which puts each cell in slot order) and records
``density`` and ``force_and_integrate``.
"""

from __future__ import annotations

from .kernels import KernelSet
from .lanes import LanePath
from .params import is_cpu_adapter


def resolve_path(choice: str, adapter_type: str | None) -> str:
    """"plain" or "lanes" for ``choice`` on an adapter of ``adapter_type`` (wgpu's
    ``adapter_info["adapter_type"]``: "CPU" for lavapipe)."""
    if choice != "auto":
        return choice
    return "lanes" if is_cpu_adapter(adapter_type) else "plain"


class PlainPath:
    """A particle an invocation, no neighbour list: two passes over the grid's particles."""

    name = "plain"
    kernel_names = ("grid_order_copy", "grid_dispatch_args", "density", "force_and_integrate")

    def __init__(self, sim):
        self.sim = sim
        self.kernels = None

    def make_kernels(self, constants: dict) -> None:
        self.kernels = KernelSet(self.sim.device, self.sim.buffers, self.kernel_names, constants)

    def begin(self, rec) -> None:
        pass

    def order_cells(self, rec) -> None:
        self.kernels.dispatch(rec, "grid_order_copy", indirect="pool_args")
        self.kernels.dispatch(rec, "grid_dispatch_args", (1, 1, 1))

    def density(self, rec) -> None:
        self.kernels.dispatch(rec, "density", indirect="args")

    def force_and_integrate(self, rec) -> None:
        self.kernels.dispatch(rec, "force_and_integrate", indirect="args")


PATHS = {"plain": PlainPath, "lanes": LanePath}
