"""Simulation: SPH smoke on GPU-resident buffers, one command encoder a step.

One :meth:`Simulation.step` records, in order::

    emit -> grid.build -> sph.density -> sph.force_and_integrate -> return_released

- ``emit`` (the report's emit_particle): free slots from the DeadList filled with new particles.
- ``grid.build`` (grid_particle_divide, the sort, grid_particle_find_start): the uniform grid
  and ParticlePoolSorted, by a counting sort or the report's bitonic sort (:mod:`.grid`).
- ``sph.density`` (simulate_particle_density and _pressure), ``sph.force_and_integrate``
  (simulate_particle_force and simulate_particle): the plain path or the lane path
  (:mod:`.sph`).
- ``return_released``: the slots released during the step back to the DeadList.

Before them the SPH path empties what it lists afresh each step (``sph.begin``).

No CPU readback inside a step: the particle count after emission and culling lives only on the
GPU (the report's atomic counters), and the passes after the grid build run as indirect
dispatches sized from it.

Coordinates are world space in metres (+y up), time in seconds, SI units throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import wgpu

from .. import gpu
from ..errors import ParameterError
from ..gpu.scan import PrefixScan
from ..spec import CHANGES, specs
from .emitter import EmissionStep, disc_lattice, make_clock
from .grid import FRAME_BYTES, GRIDS
from .kernels import KernelSet, args_buffer, dispatch_size
from .layout import (
    COUNTERS_DTYPE,
    DISPATCH_ARGS_DTYPE,
    EMITTER_DTYPE,
    GRID_FIT_DTYPE,
    GRID_FRAME_DTYPE,
    PARTICLE_DTYPE,
    SIM_UNIFORMS_DTYPE,
    SORTED_DTYPE,
    SPHERE_DTYPE,
    WALL_GAP,
    sorted_heat_bytes,
)
from .params import (
    MAX_DT,
    MAX_EMITTERS,
    MAX_SPHERES,
    SimParams,
    path_point,
    path_velocity,
)
from .sph import PATHS, resolve_path
from .uniforms import parameter_block, step_block
from .world import World

#: Fastest speed set_particles takes, m/s: the speed of light; far faster than any smoke, and
#: far below what would overflow float32 in a step.
MAX_SPEED = 299_792_458.0
#: Largest finite float32: the particle buffers' type.
FLOAT32_MAX = float(np.finfo(np.float32).max)

#: The report's stages, in its order (bench sim reports its passes under these names; tests
#: run them one by one with :meth:`Simulation.run_stages`). The report's
#: simulate_particle_pressure is done by the density pass and its simulate_particle_force by
#: the pass that integrates (simulate_particle).
STAGES = (
    "emit_particle",
    "grid_particle_divide",
    "sort_grid",
    "grid_particle_find_start",
    "simulate_particle_density",
    "simulate_particle",
)


@dataclass
class ParticleState:
    """The living particles read back from the GPU (float32, world space, SI units).

    ``index`` is each particle's ParticlePool slot (stable from emission to death). ``force``
    (internal f^p + f^v, N/m^3), ``density`` (kg/m^3) and ``pressure`` (Pa) are the values the
    last step computed from the positions it started with; ``lifetime`` is what is left (s),
    ``temperature`` the excess over the ambient air (K), ``smoke`` the visible amount (1 at
    emission, thinning as it dissipates), ``age`` the time since emission (s) and
    ``material`` the emitter's material index.
    """

    index: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    density: np.ndarray
    pressure: np.ndarray
    lifetime: np.ndarray
    temperature: np.ndarray
    smoke: np.ndarray
    age: np.ndarray
    material: np.ndarray

    def __len__(self) -> int:
        return len(self.index)


def change_cost(old: SimParams, new: SimParams) -> str:
    """What going from ``old`` to ``new`` costs: the most expensive ``Spec.change`` ("live",
    "pipeline", "rebuild") among the fields that differ; "live" when none does."""
    costs = [spec.change for name, spec in specs(SimParams).items()
             if getattr(old, name) != getattr(new, name)]
    return max(costs, key=CHANGES.index, default="live")


def released_words(capacity: int) -> int:
    """u32 words of the release marks, a bit per ParticlePool slot."""
    return -(-capacity // 32)


class Simulation:
    """SPH smoke on the GPU (Müller et al. 2003 with the report's parameters).

    ``device=None`` uses the project's adapter choice (:func:`pywgsmoke.gpu.get_device`).
    Buffers stay on the GPU: ``particle_buffer`` (ParticlePool, ``layout.PARTICLE_DTYPE`` per
    slot, a slot is alive iff its lifetime > 0) is what the renderer reads.
    ``sph_path`` is the SPH path in use ("plain" or "lanes", from ``params.sph_path``).

    ``params`` run at their resolution on the device's adapter (:meth:`SimParams.resolved`):
    ``resolution`` is the one applied and ``params`` are the resolved parameters (h, mass,
    pool and rates as the GPU uses them, ``params.resolution`` 1.0), which is what the
    renderer and every reader of ``params`` sees.
    """

    def __init__(self, params: SimParams | None = None, device=None):
        given = params if params is not None else SimParams()
        if not isinstance(given, SimParams):
            raise ValueError(f"params={params!r}: must be a SimParams")
        self.device = device if device is not None else gpu.get_device()
        #: wgpu's adapter_info["adapter_type"] of the device ("CPU" for lavapipe).
        self.adapter_type = gpu.device_adapter_info(self.device).get("adapter_type")
        #: The resolution the given parameters were resolved at (SimParams.resolution_for).
        self.resolution = given.resolution_for(self.adapter_type)
        self.params = given.resolved(self.adapter_type)
        self.capacity = self.params.max_particles
        self._check_device_limits()
        self._uniform_base = None  # (params, their SimUniforms part); see _uniforms
        self._fan = None  # (position, velocity, radius, length) while a fan blows
        self._make_buffers()
        self._make_stages()
        self._clock = make_clock(self.params, len(self._emit_points), self.capacity)
        self.time = 0.0
        self.steps = 0
        self.reset()

    # ----------------------------------------------------------------------------------------
    # Set-up

    def _check_device_limits(self) -> None:
        limits = self.device.limits
        binding = limits["max-storage-buffer-binding-size"]
        max_buffer = limits["max-buffer-size"]
        limit = min(binding, max_buffer)
        pool_bytes = self.capacity * PARTICLE_DTYPE.itemsize
        # A pool the resolution grew says so: the user wrote max_particles / r^3.
        pool = f"max_particles={self.capacity}" + (
            f" (at resolution {self.resolution:g})" if self.resolution != 1.0 else "")
        if pool_bytes > limit:
            raise ParameterError(
                f"{pool}: needs {pool_bytes} bytes per particle buffer, "
                f"the device allows {limit} (at most {limit // PARTICLE_DTYPE.itemsize} particles)"
            )
        cell_bytes = 4 * (self.params.max_cells + 1)
        if cell_bytes > limit:
            raise ParameterError(
                f"{pool}: the grid's {self.params.max_cells} cells need "
                f"{cell_bytes} bytes, the device allows {limit}")

    def _make_buffers(self) -> None:
        """The buffers whose size follows the capacity alone."""
        dev, n = self.device, self.capacity
        self._capacity_buffers = {
            "uniforms": dev.create_buffer(
                label="SimUniforms", size=SIM_UNIFORMS_DTYPE.itemsize,
                usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST),
            "pool": gpu.storage_buffer(dev, n * PARTICLE_DTYPE.itemsize, label="ParticlePool",
                                       extra_usage=wgpu.BufferUsage.VERTEX),
            "sorted": gpu.storage_buffer(dev, n * SORTED_DTYPE.itemsize + sorted_heat_bytes(n),
                                         label="ParticlePoolSorted"),
            "dead_list": gpu.storage_buffer(dev, 4 * n, label="DeadList"),
            "grid_keys": gpu.storage_buffer(dev, 4 * n, label="GridList.keys"),
            "grid_values": gpu.storage_buffer(dev, 4 * n, label="GridList.values"),
            "counters": gpu.storage_buffer(dev, COUNTERS_DTYPE.itemsize, label="Counters"),
            # Indirect dispatches over the grid's particles and over the slots in use
            # (Counters.high_water; emit_reserve and _write_state keep it).
            "args": args_buffer(dev, "DispatchArgs"),
            "pool_args": args_buffer(dev, "PoolArgs"),
            # Per slot (cell, rank in the cell) of the counting build, and the GridList
            # values before each cell is ordered (sim/grid/counting.wgsl, order_copy.wgsl).
            "slot_cell": gpu.storage_buffer(dev, 8 * n, label="GridCount.slot_cell"),
            "unordered": gpu.storage_buffer(dev, 4 * n, label="GridList.unordered"),
            # A bit per slot, set when the slot is released during a step (release.wgsl;
            # dead.wgsl clears them when it returns the slots).
            "released": gpu.storage_buffer(dev, 4 * released_words(n), label="Released"),
        }
        self.buffers = dict(self._capacity_buffers)
        self.particle_buffer = self.buffers["pool"]

    def _make_scene_buffers(self) -> None:
        """The buffers whose size follows the parameters: grid cells, spheres, emitter."""
        dev, p = self.device, self.params
        # The capacity's buffers, then these; the SPH path adds its own.
        b = self.buffers = dict(self._capacity_buffers)
        self._emit_points = disc_lattice(p.emitter_radius, p.lattice_spacing)
        points4 = np.zeros((len(self._emit_points), 4), np.float32)
        points4[:, :2] = self._emit_points
        # The fitted grid's table: up to max_cells cells and one always empty after them, so
        # that the StartIndexList (the counting build's prefix sum) ends with the count and
        # cell c holds starts[c] .. starts[c + 1].
        cells = p.max_cells + 1
        b["cell_counts"] = gpu.storage_buffer(dev, 4 * cells, label="GridCount.cell_counts")
        b["cell_starts"] = gpu.storage_buffer(dev, 4 * cells, label="StartIndexList")
        self.scan = PrefixScan(dev, cells, b["cell_counts"], b["cell_starts"])
        b["grid_fit"] = gpu.storage_buffer(dev, GRID_FIT_DTYPE.itemsize, label="GridFit")
        self.set_grid()
        # A uniform buffer of MAX_SPHERES: every invocation reads the same sphere at a time,
        # and a uniform load is one load where a storage load is one per SIMD lane on
        # llvmpipe.
        b["spheres"] = dev.create_buffer(
            label="Spheres", size=MAX_SPHERES * SPHERE_DTYPE.itemsize,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self._place_spheres()
        b["emitters"] = dev.create_buffer(
            label="Emitters", size=MAX_EMITTERS * EMITTER_DTYPE.itemsize,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        b["emit_points"] = gpu.upload(dev, points4, label="EmitterLattice")

    def set_grid(self, lo=(0, 0, 0), dims=(1, 1, 1)) -> None:
        """A grid of ``dims`` cells of the finest size from cell ``lo`` of the lattice into
        SimUniforms' GridFrame, until a step fits one to the particles: stages run alone on
        prepared buffers (run_stages without the grid's divide) read it there."""
        dims = tuple(int(d) for d in dims)
        if min(dims) < 1 or dims[0] * dims[1] * dims[2] > self.params.max_cells:
            raise ValueError(f"dims={dims}: 1 to {self.params.max_cells} cells in all")
        frame = np.zeros((), GRID_FRAME_DTYPE)
        frame["grid_lo"] = lo
        frame["cell_size"] = self.params.cell_size
        frame["grid_dims"] = dims
        frame["num_cells"] = dims[0] * dims[1] * dims[2]
        self.device.queue.write_buffer(self.buffers["uniforms"], 0, frame.tobytes())

    def read_grid(self) -> GridFrame:
        """The grid the last step fitted to the particles (waits for the GPU)."""
        fit = gpu.download(self.device, self.buffers["grid_fit"], GRID_FIT_DTYPE, 1)[0]
        frame = fit["frame"]
        cell = float(frame["cell_size"])
        lo = tuple(int(c) for c in frame["grid_lo"])
        origin = tuple(float(o) + c * cell for o, c in zip(self.params.domain_min, lo))
        return GridFrame(lo, cell, tuple(int(d) for d in frame["grid_dims"]),
                         int(frame["num_cells"]), int(fit["coarsening"]), origin)

    def _place_spheres(self) -> None:
        """The spheres where the parameters put them, at rest, into the GPU's sphere buffer."""
        p = self.params
        spheres = np.zeros(MAX_SPHERES, SPHERE_DTYPE)
        for i, (center, radius) in enumerate(p.spheres):
            spheres[i] = (center, radius, (0.0, 0.0, 0.0))
        self._spheres = spheres
        # Where each sphere is, exactly as given (the GPU's copy is float32).
        self._sphere_centers = [tuple(center) for center, _ in p.spheres]
        self.device.queue.write_buffer(self.buffers["spheres"], 0, spheres.tobytes())

    def _make_stages(self) -> None:
        """The buffers the parameters size, the grid build, the SPH path and every kernel, for
        the current parameters (made again when a "rebuild" parameter changes)."""
        p = self.params
        self.sph_path = resolve_path(p.sph_path, self.adapter_type)
        self._make_scene_buffers()
        self.grid = GRIDS[p.grid_sort](self)
        self.sph = PATHS[self.sph_path](self)
        self._make_kernels()

    def _make_kernels(self) -> None:
        """Every kernel's pipeline and bind group over the current buffers (made again when a
        "pipeline" parameter changes: a switch or count compiled into the shaders)."""
        p = self.params
        # The switches of common.wgsl, as pipeline constants.
        constants = {"WALLS": p.wall_mask, "CLAMP_PRESSURE": p.clamp_pressure,
                     "SPHERE_COUNT": len(p.spheres), "TURBULENCE": p.turbulence > 0,
                     "EMIT_STREAM": p.emit_pattern == "stream" or bool(p.emitters),
                     "EMITTER_COUNT": len(p.emitter_list), "HEAT_MIXING": p.heat_mixing > 0}
        names = ("emit_reserve", "emit_particle", *self.grid.kernel_names, "dead_return")
        self.kernels = KernelSet(self.device, self.buffers, names, constants)
        self.sph.make_kernels(constants)

    @property
    def sorter(self):
        """The bitonic sorter of the GridList (made on first use: the counting build needs
        none)."""
        if getattr(self, "_sorter", None) is None:
            from ..gpu.sort import BitonicSorter

            self._sorter = BitonicSorter(self.device, self.capacity)
        return self._sorter

    def buffer_sizes(self) -> dict[str, int]:
        """Bytes of every GPU buffer the simulation holds, by name (``buffers``, then the
        prefix scan's levels and, when made, the sorter's)."""
        sizes = {name: buf.size for name, buf in self.buffers.items()}
        sizes["scan levels"] = self.scan.nbytes
        if getattr(self, "_sorter", None) is not None:
            sizes["sorter (plan, state, indirect args)"] = self._sorter.nbytes
        return sizes

    def _uniforms(self, dt: float, emission: EmissionStep) -> np.ndarray:
        """SimUniforms for one step (the parameters' part made once per set of parameters)."""
        p = self.params
        if self._uniform_base is None or self._uniform_base[0] is not p:
            self._uniform_base = (p, parameter_block(p, self.capacity, len(self._emit_points)))
        u = step_block(self._uniform_base[1], p, self.time, dt, emission)
        if self._fan is not None:
            u["fan_position"], u["fan_velocity"], u["fan_radius"], u["fan_length"] = self._fan
        return u

    def set_params(self, params: SimParams) -> None:
        """Change parameters live (a parameter panel, a scripted scene); the particles stay.

        ``params`` are resolved as the constructor's are (:meth:`SimParams.resolved` on this
        device's adapter) and compared, resolved, with ``self.params``: ``sim.params.replace(...)``
        (already resolved) and the scene's own parameters with a change both work.
        Everything may change but the resolved ``max_particles`` (make a new Simulation for
        that, or for another resolution). What is made again follows the changed fields'
        declared cost (``Spec.change``): "live" ones only change the uniform block of the next
        step; "pipeline" ones remake the kernels (and place the spheres again); "rebuild"
        ones, or an emitter lattice of other points, also remake the buffers they size. A new
        domain or smoothing radius rebuilds the grid; particles outside the new domain return
        to the DeadList at the next step.
        """
        if not isinstance(params, SimParams):
            raise ValueError(f"params={params!r}: must be a SimParams")
        resolution = params.resolution_for(self.adapter_type)
        params = params.resolved(self.adapter_type)
        if params.max_particles != self.capacity:
            at = f" at resolution {resolution:g}" if resolution != 1.0 else ""
            raise ValueError(
                f"max_particles={params.max_particles}{at}: a running simulation keeps its "
                f"capacity {self.capacity}; create a new Simulation instead")
        old = self.params
        cost = change_cost(old, params)
        self.params = params
        try:
            self._check_device_limits()
        except ValueError:
            self.params = old
            raise
        lattice = disc_lattice(params.emitter_radius, params.lattice_spacing)
        if cost == "rebuild" or not np.array_equal(lattice, self._emit_points):
            self._make_stages()
        elif cost == "pipeline":
            if params.spheres != old.spheres:
                self._place_spheres()
            self._make_kernels()
        # The emission goes on where it was: the same serial numbers, the time since the last
        # layer (lattice) or the fractions of a particle owed (stream).
        old_clock = self._clock
        self._clock = make_clock(params, len(self._emit_points), self.capacity)
        self._clock.continue_from(old_clock)

    # ----------------------------------------------------------------------------------------
    # Obstacles and air the application moves

    @property
    def spheres(self) -> tuple:
        """The spheres where they are now: ((x, y, z), radius) each, world m (params.spheres
        as moved by :meth:`move_sphere`)."""
        return tuple((center, radius) for center, (_, radius) in
                     zip(self._sphere_centers, self.params.spheres))

    @property
    def world(self) -> World:
        """The box and the spheres where they are now (what the renderer draws)."""
        return World.of(self.params, self.spheres)

    def move_sphere(self, index: int, center, velocity=(0.0, 0.0, 0.0)) -> None:
        """Put sphere ``index`` (of params.spheres) at ``center`` (world m), moving at
        ``velocity`` (m/s): from the next step particles it meets are pushed out with the
        sphere's velocity, so a sphere moved through smoke pushes the smoke instead of
        passing through it. Give the velocity the sphere really has (its displacement over
        the time since the last move), or 0 for a sphere put somewhere at rest."""
        count = len(self.params.spheres)
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < count:
            raise ValueError(f"index={index!r}: the scene has spheres 0..{count - 1}"
                             if count else f"index={index!r}: the scene has no spheres")
        center = _as_array("center", center, (3,))
        velocity = _as_array("velocity", velocity, (3,))
        self._sphere_centers[index] = tuple(float(c) for c in center)
        self._spheres[index]["center"] = center
        self._spheres[index]["velocity"] = velocity
        self.device.queue.write_buffer(self.buffers["spheres"], 0, self._spheres.tobytes())

    def _follow_sphere_paths(self, dt: float) -> None:
        """Spheres on a path (params.sphere_paths) where the path has them at this step's end,
        moving at its velocity over the step."""
        paths = [(i, path) for i, path in enumerate(self.params.sphere_paths) if path]
        if not paths:
            return
        for i, path in paths:
            self._sphere_centers[i] = path_point(path, self.time + dt)
            self._spheres[i]["center"] = self._sphere_centers[i]
            self._spheres[i]["velocity"] = path_velocity(path, self.time + 0.5 * dt)
        self.device.queue.write_buffer(self.buffers["spheres"], 0, self._spheres.tobytes())

    def set_fan(self, position=None, velocity=(0.0, 0.0, 0.0), radius: float = 0.15,
                length: float = 1.0) -> None:
        """Blow air from ``position`` (world m) along ``velocity`` (m/s on the jet's axis) in a
        jet ``radius`` m across, ``length`` m long (fading out over its last two fifths);
        ``set_fan()`` turns it off. The smoke follows through its air drag."""
        if position is None:
            self._fan = None
            return
        position = _as_array("position", position, (3,))
        velocity = _as_array("velocity", velocity, (3,))
        for name, value in (("radius", radius), ("length", length)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{name}={value!r}: must be a number > 0 (m)")
        self._fan = (position, velocity, float(radius), float(length))

    # ----------------------------------------------------------------------------------------
    # State

    def reset(self) -> None:
        """Empty pool: every slot dead, emission clock back to zero."""
        self._write_state(0, None, None, None)

    def set_particles(self, position, velocity, lifetime, *, temperature=None,
                      smoke=None) -> None:
        """Replace the pool: particle i goes to slot i, every other slot is dead.

        ``position`` and ``velocity`` are (n, 3) (world m, m/s), ``lifetime`` (n,) seconds > 0;
        n <= max_particles. ``temperature`` (n,) K above the ambient air (default 0) and
        ``smoke`` (n,) the visible amount 0..1 (default 1). Real numbers only (no complex, bool
        or string arrays), finite in float32, speeds at most MAX_SPEED. A particle on an upper
        face of the release region is moved just inside, as the walls do (the region is
        [release_min, release_max): the box where its faces are walls); one outside it
        returns to the DeadList at the first step. Resets the emission clock.
        """
        pos = _as_array("position", position, (None, 3))
        n = len(pos)
        vel = _as_array("velocity", velocity, (n, 3))
        life = _as_array("lifetime", lifetime, (n,))
        if n > self.capacity:
            raise ParameterError(
                f"set_particles: {n} particles, max_particles is {self.capacity}")
        if n and not (life > 0).all():
            bad = life[~(life > 0)][0]
            raise ParameterError(f"lifetime contains {bad}: every lifetime must be > 0 s")
        speed = np.sqrt((vel.astype(np.float64) ** 2).sum(axis=1)) if n else np.zeros(0)
        if n and speed.max() > MAX_SPEED:
            i = int(np.argmax(speed))
            raise ParameterError(f"velocity[{i}]: speed {speed[i]:.4g} m/s, at most "
                                 f"{MAX_SPEED:.4g} m/s (the speed of light)")
        extra = {}
        if temperature is not None:
            extra["temperature"] = _as_array("temperature", temperature, (n,))
        if smoke is not None:
            extra["smoke"] = _as_array("smoke", smoke, (n,))
            if n and not ((extra["smoke"] >= 0) & (extra["smoke"] <= 1)).all():
                raise ParameterError("smoke: every amount must be in [0, 1]")
        self._write_state(n, _inside_upper_faces(pos, self.params.release_max), vel, life,
                          **extra)

    def _write_state(self, n, pos, vel, life, **extra) -> None:
        pool = np.zeros(self.capacity, PARTICLE_DTYPE)
        pool["smoke"] = 1.0
        if n:
            pool["position"][:n], pool["velocity"][:n], pool["lifetime"][:n] = pos, vel, life
            for name, values in extra.items():
                pool[name][:n] = values
        # DeadList is a stack whose top is handed out first: put the lowest free slot on top.
        dead = np.arange(self.capacity - 1, n - 1, -1, dtype=np.uint32)
        dead_list = np.zeros(self.capacity, np.uint32)
        dead_list[: len(dead)] = dead
        counters = np.zeros((), COUNTERS_DTYPE)
        counters["dead"] = len(dead)
        counters["high_water"] = n
        pool_args = np.array([(*dispatch_size(n), n)], DISPATCH_ARGS_DTYPE)
        q = self.device.queue
        q.write_buffer(self.buffers["pool_args"], 0, pool_args.tobytes())
        q.write_buffer(self.buffers["released"], 0, bytes(self.buffers["released"].size))
        q.write_buffer(self.buffers["pool"], 0, pool.tobytes())
        q.write_buffer(self.buffers["dead_list"], 0, dead_list.tobytes())
        q.write_buffer(self.buffers["counters"], 0, counters.tobytes())
        self._clock.reset()
        self.time = 0.0
        self.steps = 0

    def read_particles(self) -> ParticleState:
        """The living particles (waits for the GPU; for tests, export and diagnostics)."""
        pool = gpu.download(self.device, self.buffers["pool"], PARTICLE_DTYPE, self.capacity)
        alive = np.flatnonzero(pool["lifetime"] > 0).astype(np.uint32)
        rec = pool[alive]
        return ParticleState(
            index=alive,
            position=rec["position"].copy(),
            velocity=rec["velocity"].copy(),
            force=rec["force"].copy(),
            density=rec["density"].copy(),
            pressure=rec["pressure"].copy(),
            lifetime=rec["lifetime"].copy(),
            temperature=rec["temperature"].copy(),
            smoke=rec["smoke"].copy(),
            age=rec["age"].copy(),
            material=rec["material"].copy(),
        )

    def read_counters(self) -> np.ndarray:
        """The Counters record (dead, grid, ... ; waits for the GPU)."""
        return gpu.download(self.device, self.buffers["counters"], COUNTERS_DTYPE, 1)[0]

    def read_buffer(self, name: str, dtype, count: int | None = None) -> np.ndarray:
        """Any internal buffer by name (see ``buffers``), for tests and diagnostics."""
        return gpu.download(self.device, self.buffers[name], dtype, count)

    @property
    def dead_count(self) -> int:
        """Free slots (the DeadList counter)."""
        return int(self.read_counters()["dead"])

    @property
    def alive_count(self) -> int:
        """Living particles: capacity minus the DeadList counter."""
        return self.capacity - self.dead_count

    # ----------------------------------------------------------------------------------------
    # The step

    def step(self, dt: float | None = None, timer: gpu.PassTimer | None = None) -> None:
        """Advance one frame of ``dt`` seconds (default ``params.dt``): every stage, one
        submission, no readback. ``timer`` (a PassTimer after ``begin()``) times each pass."""
        self._submit(dt, timer, True, self._record_step)

    def _record_step(self, rec) -> None:
        self.emit(rec)
        self.grid.build(rec)
        self.sph.density(rec)
        self.sph.force_and_integrate(rec)
        self.return_released(rec)

    def advance(self, seconds: float, timer: gpu.PassTimer | None = None) -> int:
        """Advance ``seconds`` of simulated time in equal substeps no larger than
        ``params.dt``; returns the number of steps taken (for frames of a given rate)."""
        if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) \
                or not math.isfinite(seconds) or seconds < 0:
            raise ValueError(f"seconds={seconds!r}: must be a finite number >= 0")
        if seconds == 0:
            return 0
        count = max(1, math.ceil(seconds / self.params.dt - 1e-9))
        for _ in range(count):
            self.step(seconds / count, timer)
        return count

    def run_stages(self, stages, dt: float | None = None,
                   timer: gpu.PassTimer | None = None) -> None:
        """Record and submit some of the report's stages (a subsequence of STAGES, in order) as
        one step, then return the released slots: tests run single stages on prepared
        buffers."""
        unknown = [s for s in stages if s not in STAGES]
        if unknown:
            raise ValueError(f"unknown stage(s) {unknown}; stages are {list(STAGES)}")
        methods = {
            "emit_particle": self.emit,
            "grid_particle_divide": self.grid.divide,
            "sort_grid": self.grid.sort,
            "grid_particle_find_start": self.grid.find_start,
            "simulate_particle_density": self.sph.density,
            "simulate_particle": self.sph.force_and_integrate,
        }

        def record(rec):
            for stage in stages:
                methods[stage](rec)
            self.return_released(rec)

        self._submit(dt, timer, "emit_particle" in stages, record)

    def _submit(self, dt, timer, emitting: bool, record) -> None:
        dt = self._check_dt(dt)
        self._emission = self._clock.advance(dt, self.time) if emitting else EmissionStep(
            0, self._clock.serial, 0.0, math.inf)
        queue = self.device.queue
        uniforms = self._uniforms(dt, self._emission)
        # All but the GridFrame, which the GPU fits (grid.fit) and later stages read.
        queue.write_buffer(self.buffers["uniforms"], FRAME_BYTES,
                           uniforms.tobytes()[FRAME_BYTES:])
        queue.write_buffer(self.buffers["grid_fit"], 0, _EMPTY_BOUNDS)
        self._follow_sphere_paths(dt)
        if self._emission.emitters is not None and self._emission.count:
            queue.write_buffer(self.buffers["emitters"], 0, self._emission.emitters.tobytes())
        encoder = self.device.create_command_encoder(label="simulation step")
        rec = gpu.PassRecorder(encoder, timer)
        self.sph.begin(rec)
        record(rec)
        rec.close()
        if timer is not None:
            timer.resolve(encoder)
        self.device.queue.submit([encoder.finish()])
        self.time += dt
        self.steps += 1

    def _check_dt(self, dt) -> float:
        if dt is None:
            return self.params.dt
        if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt) \
                or not 0 < dt <= MAX_DT:
            raise ValueError(f"dt={dt!r}: allowed range (0, {MAX_DT}] s")
        return float(dt)

    def emit(self, rec) -> None:
        """The report's emit_particle: this step's new particles into free slots (two
        dispatches: emit_reserve takes the slots, so DeadList never underflows)."""
        count = self._emission.count
        if count == 0:
            return
        self.kernels.dispatch(rec, "emit_reserve", (1, 1, 1))
        self.kernels.dispatch(rec, "emit_particle", dispatch_size(count))

    def return_released(self, rec) -> None:
        """The slots released by this step's stages back to DeadList, in slot order."""
        self.kernels.dispatch(rec, "dead_return", (1, 1, 1))


@dataclass(frozen=True)
class GridFrame:
    """A grid fitted to the particles: its first cell ``lo`` (in cells from the box's lower
    corner), cell edge ``cell_size`` (m; ``coarsening`` times h / cells_per_h), cells per axis
    ``dims``, ``num_cells`` and the world position of its lower corner ``origin`` (m)."""

    lo: tuple[int, int, int]
    cell_size: float
    dims: tuple[int, int, int]
    num_cells: int
    coarsening: int
    origin: tuple[float, float, float]


#: GridFit's bounds before a step's particles: lo above every cell, hi below.
_EMPTY_BOUNDS = np.array([2**31 - 1] * 3 + [-(2**31 - 1)] * 3, np.int32).tobytes()


def _as_array(name: str, value, shape) -> np.ndarray:
    """``value`` as float32 of ``shape`` (None: any length); ParameterError unless it holds
    real numbers that stay finite in float32 (1e39 would become inf there)."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: must be an array of numbers") from None
    if raw.dtype.kind == "O":
        # Mixed Python objects: numbers only, converted one by one (a complex refuses).
        try:
            raw = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ParameterError(f"{name}: must be an array of real numbers") from None
    if raw.dtype.kind not in "iuf":
        what = {"c": "complex numbers", "b": "booleans", "U": "strings", "S": "bytes"}.get(
            raw.dtype.kind, f"{raw.dtype} values")
        raise ParameterError(f"{name}: holds {what}, must be real numbers")
    arr = raw.astype(np.float64)
    expected = tuple(len(arr) if s is None and arr.ndim else s for s in shape)
    if arr.ndim != len(shape) or arr.shape != expected:
        want = "x".join("n" if s is None else str(s) for s in shape)
        raise ParameterError(f"{name}: shape {arr.shape}, expected ({want})"
                             + (f" with n={expected[0]}" if shape[0] is not None else ""))
    if not np.isfinite(arr).all():
        raise ParameterError(f"{name}: contains NaN or inf")
    big = np.abs(arr) > FLOAT32_MAX
    if big.any():
        raise ParameterError(f"{name}: {arr[big][0]:.4g} is outside the float32 range "
                             f"(+-{FLOAT32_MAX:.4g})")
    return arr.astype(np.float32)


def _inside_upper_faces(pos: np.ndarray, domain_max) -> np.ndarray:
    """Positions on an upper face of the box (domain_max, in float32) moved WALL_GAP inside,
    as the walls of simulate_particle place them, so the half-open grid keeps them."""
    top = np.asarray(domain_max, np.float32)
    on_face = pos == top
    if not on_face.any():
        return pos
    # Where the gap is below float32's resolution (a large box), the next float down.
    below = np.minimum(top - np.float32(WALL_GAP), np.nextafter(top, np.float32(-np.inf)))
    inside = np.broadcast_to(below, pos.shape)
    return np.where(on_face, inside, pos).astype(np.float32)
