"""The simulation: SPH smoke on the GPU (:class:`Simulation`) and its parameters
(:class:`SimParams`)."""

from .params import SimParams

__all__ = ["STAGES", "ParticleState", "SimParams", "Simulation"]


def __getattr__(name):
    # Lazy: the parameters (scene files, the command line's checks) need no wgpu.
    if name in ("Simulation", "ParticleState", "STAGES"):
        from . import simulation

        return getattr(simulation, name)
    raise AttributeError(f"module 'pywgsmoke.sim' has no attribute {name!r}")
