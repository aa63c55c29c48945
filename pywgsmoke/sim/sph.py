"""The SPH passes (the seed's stages 5-8): density with pressure, then force with
integration. Two paths, the same sums (SimParams.sph_path):

- :class:`PlainPath` (wgsl/sim/sph): one invocation a particle, each searching the rows of
  cells around it; the default on GPUs.
- :class:`LanePath` (wgsl/sim/sph/lanes): density groups of up to eight particles of a cell
  (or a pair of cells) in the vec4 lanes of one invocation, which list their neighbours for
  the force pass. Every candidate load then serves up to eight particles, which is what CPU
  adapters (llvmpipe) pay for: there it halves the step. The default on CPU adapters.

Both meet each particle's neighbours in the same order (the grid search's: rows, then sorted
index ascending), so they give the same particles within float rounding.
"""

from __future__ import annotations


def resolve_path(choice: str, adapter_type: str | None) -> str:
    """"plain" or "lanes" for ``choice`` on an adapter of ``adapter_type`` (wgpu's
    ``adapter_info["adapter_type"]``: "CPU" for lavapipe)."""
    if choice != "auto":
        return choice
    return "lanes" if adapter_type == "CPU" else "plain"


class PlainPath:
    """A particle an invocation, no neighbour list: two passes over the grid's particles."""

    name = "plain"
    kernels = ("density", "force_and_integrate")
    #: What grid_order_copy must make for this path (the density groups: no).
    density_groups = False

    def __init__(self, sim):
        self.sim = sim

    def density(self, rec) -> None:
        self.sim.kernels.dispatch(rec, "density", indirect="args")

    def force_and_integrate(self, rec) -> None:
        self.sim.kernels.dispatch(rec, "force_and_integrate", indirect="args")


class LanePath:
    """Density groups in vec4 lanes with a neighbour list (wgsl/sim/sph/lanes)."""

    name = "lanes"
    kernels = ("simulate_particle_density", "simulate_particle_density_four",
               "simulate_particle_density_wide", "simulate_particle", "dense_dispatch_args",
               "simulate_particle_groups")
    density_groups = True

    def __init__(self, sim):
        self.sim = sim

    def density(self, rec) -> None:
        # The three kinds of density group grid_order_copy listed: more than four, at most
        # four (their own pipeline, one vec4 of lanes), and the wide groups of dense cells.
        k = self.sim.kernels
        k.dispatch(rec, "simulate_particle_density", indirect="group_args")
        k.dispatch(rec, "simulate_particle_density_four", indirect="four_args")
        k.dispatch(rec, "simulate_particle_density_wide", indirect="wide_args")

    def force_and_integrate(self, rec) -> None:
        # Over the neighbour lists, then by grid search for the groups whose list did not fit.
        k = self.sim.kernels
        k.dispatch(rec, "simulate_particle", indirect="args")
        k.dispatch(rec, "dense_dispatch_args", (1, 1, 1))
        k.dispatch(rec, "simulate_particle_groups", indirect="dense_args")


PATHS = {"plain": PlainPath, "lanes": LanePath}
