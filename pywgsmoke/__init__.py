"""pywgsmoke: real-time SPH smoke on the GPU with volumetric shadows (wgpu-py + WGSL)."""

__version__ = "0.1.0"

__all__ = ["BitonicSorter", "sort_pairs", "Simulation", "SimParams", "__version__"]


def __getattr__(name):
    # Lazy, so `import pywgsmoke` (and `pywgsmoke --help`) does not load wgpu.
    if name in ("BitonicSorter", "sort_pairs"):
        from . import sort

        return getattr(sort, name)
    if name in ("Simulation",):
        from . import sim

        return getattr(sim, name)
    if name in ("SimParams",):
        from .sim import params

        return getattr(params, name)
    raise AttributeError(f"module 'pywgsmoke' has no attribute {name!r}")
