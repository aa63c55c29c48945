"""The simulation: SPH smoke on the GPU (:class:`Simulation`), its parameters
(:class:`SimParams`) and its colliders as they are now (:class:`World`)."""

from .params import SimParams
from .world import World

__all__ = ["STAGES", "ParticleState", "SimParams", "Simulation", "World"]


def __getattr__(name):
    # Lazy: the parameters (scene files, the command line's checks) need no wgpu.
    if name in ("Simulation", "ParticleState", "STAGES"):
        from . import simulation

        return getattr(simulation, name)
    raise AttributeError(f"module 'pywgsmoke.sim' has no attribute {name!r}")
