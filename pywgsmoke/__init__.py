"""pywgsmoke: real-time SPH smoke on the GPU with volumetric shadows (wgpu-py + WGSL).

The smoke is simulated with SPH (Müller et al. 2003) in WGSL compute shaders and drawn with
half-angle slicing, a light buffer, shadow maps and sun shafts. Everything stays on the GPU;
any WebGPU adapter works, Mesa's lavapipe included.

The parts:

- :class:`Simulation` (``pywgsmoke.sim``): the particles on the GPU. ``advance(seconds)``
  follows simulated time in substeps no larger than ``dt``; ``read_particles()`` reads the
  living particles back as numpy arrays (positions in m, velocities in m/s, density in
  kg/m^3, pressure in Pa, lifetime in s).
- :class:`SimParams`: the physics and the emitter (SI units; ``replace(**changes)``).
- :class:`Renderer` (``pywgsmoke.render``): draws a simulation into an image or a texture.
- ``pywgsmoke.scenefile``: scene files (TOML); ``scenefile.default()`` is the built-in scene,
  ``scenefile.load(path)`` reads one, ``scenefile.dump()`` writes every key with its unit.
- ``pywgsmoke.app.SmokeApp``: the interactive viewer on any rendercanvas canvas (a desktop
  window, or a Jupyter widget through ``pywgsmoke.app.notebook()``).

Example: one second of the default scene, rendered to an array::

    from pywgsmoke import Renderer, Simulation, scenefile

    config = scenefile.default()                 # or scenefile.load("my_scene.toml")
    sim = Simulation(config.sim)
    renderer = Renderer(sim.device, (640, 360), config.scene, config.render)
    sim.advance(1.0)                             # simulated seconds
    image = renderer.render(sim, config.camera)  # 360 x 640 x 4 uint8, sRGB
    state = sim.read_particles()
    print(len(state), "particles, mean density", state.density.mean(), "kg/m^3")

The command line does the same from a shell: ``pywgsmoke render --output smoke.mp4``,
``pywgsmoke run`` (the live window), ``pywgsmoke --help``.
"""

__version__ = "0.1.0"

__all__ = ["BitonicSorter", "Renderer", "SimParams", "Simulation", "__version__", "sort_pairs"]


def __getattr__(name):
    # Lazy, so `import pywgsmoke` (and `pywgsmoke --help`) does not load wgpu.
    if name in ("BitonicSorter", "sort_pairs"):
        from .gpu import sort

        return getattr(sort, name)
    if name in ("Simulation",):
        from . import sim

        return getattr(sim, name)
    if name in ("SimParams",):
        from .sim import params

        return getattr(params, name)
    if name in ("Renderer",):
        from .render import renderer

        return getattr(renderer, name)
    raise AttributeError(f"module 'pywgsmoke' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
