"""Simulation: the seed's per-frame compute sequence on GPU-resident buffers, nothing else.

One :meth:`Simulation.step` is, in order (SPEC section 5)::

    emit_particle -> grid_particle_divide -> sort GridList -> grid_particle_find_start
    -> simulate_particle_density (with simulate_particle_pressure)
    -> simulate_particle (with simulate_particle_force)

all recorded into one command encoder, with no CPU readback inside the step. The particle
count after emission and culling lives only on the GPU (the seed's atomic counters); the stages
after grid_particle_divide run as indirect dispatches sized from it.

Coordinates are world space in metres (+y up), time in seconds, SI units throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import wgpu

from . import gpu
from .emitter import EmissionClock, EmissionStep, disc_basis, disc_lattice
from .layout import (
    COUNTERS_DTYPE,
    DISPATCH_ARGS_DTYPE,
    GROUP_SIZE,
    LIST_SLOTS,
    MAX_GROUPS_X,
    PARTICLE_DTYPE,
    SIM_UNIFORMS_DTYPE,
    SIM_WORKGROUP,
    SORTED_DTYPE,
    SPHERE_DTYPE,
    counters_offset,
)
from .params import MAX_DT, MAX_SPHERES, SimParams
from .scan import PrefixScan

#: The stages of one step, in the seed's order. The seed's simulate_particle_pressure (eq. 6,
#: each particle's pressure from its own density) is done by the density pass, which writes
#: the pressure with the density (sph_density.wgsl).
STAGES = (
    "emit_particle",
    "grid_particle_divide",
    "sort_grid",
    "grid_particle_find_start",
    "simulate_particle_density",
    # The force and the integration in one pass (wgsl/sph.wgsl): each particle is integrated
    # as soon as its force is summed.
    "simulate_particle",
)

# Buffer bindings shared by every simulation shader (the same numbers in each .wgsl file).
_B_UNIFORMS, _B_POOL, _B_SORTED, _B_DEAD, _B_KEYS, _B_VALUES = 0, 1, 2, 3, 4, 5
_B_CELLS, _B_COUNTERS, _B_ARGS, _B_SPHERES, _B_EMIT_POINTS, _B_ARGS_OUT = 6, 7, 8, 9, 10, 11
_B_CELL_COUNTS, _B_SLOT_CELL, _B_UNORDERED = 12, 14, 15
_B_RELEASED = 16
_B_NEIGHBOURS, _B_GROUPS, _B_GROUP_ARGS, _B_GROUP_ARGS_OUT = 19, 21, 22, 23
_B_LIST_REFS, _B_DENSE_GROUPS, _B_DENSE_ARGS, _B_DENSE_ARGS_OUT = 24, 25, 26, 27
_B_POOL_ARGS = 28
_B_WIDE_ARGS_OUT, _B_WIDE_ARGS, _B_FOUR_ARGS_OUT = 31, 32, 33

# kernel -> (shader file, bindings it uses). Auto layouts hold only what an entry point uses,
# so each bind group is made from its own list. A kernel is the entry point of its name, but
# for the variants in _VARIANTS.
_KERNELS = {
    "emit_reserve": ("emit.wgsl", (_B_UNIFORMS, _B_COUNTERS, _B_POOL_ARGS)),
    "emit_particle": ("emit.wgsl", (_B_UNIFORMS, _B_POOL, _B_DEAD, _B_COUNTERS, _B_EMIT_POINTS)),
    "grid_particle_divide": (
        "grid.wgsl", (_B_UNIFORMS, _B_POOL, _B_RELEASED, _B_KEYS, _B_VALUES, _B_COUNTERS)),
    "grid_particle_find_start": ("grid.wgsl", (_B_KEYS, _B_CELLS, _B_COUNTERS)),
    "grid_order_copy": ("grid.wgsl", (
        _B_UNIFORMS, _B_POOL, _B_SORTED, _B_KEYS, _B_VALUES, _B_CELLS, _B_COUNTERS,
        _B_UNORDERED, _B_GROUPS)),
    # The counting-sort grid build (grid_sort="counting").
    "grid_count_divide": ("grid_counting.wgsl", (
        _B_UNIFORMS, _B_POOL, _B_RELEASED, _B_CELL_COUNTS, _B_SLOT_CELL)),
    "grid_scatter": ("grid_counting.wgsl", (
        _B_UNIFORMS, _B_KEYS, _B_CELLS, _B_SLOT_CELL, _B_UNORDERED)),
    "group_dispatch_args": ("grid.wgsl", (
        _B_COUNTERS, _B_ARGS_OUT, _B_GROUP_ARGS_OUT, _B_WIDE_ARGS_OUT, _B_FOUR_ARGS_OUT)),
    "simulate_particle_density": ("sph_density.wgsl", (
        _B_UNIFORMS, _B_SORTED, _B_CELLS, _B_NEIGHBOURS, _B_GROUPS,
        _B_GROUP_ARGS, _B_LIST_REFS, _B_COUNTERS, _B_DENSE_GROUPS)),
    # The same entry point for the groups of at most GROUP_SIZE (their list and dispatch).
    "simulate_particle_density_four": ("sph_density.wgsl", (
        _B_UNIFORMS, _B_SORTED, _B_CELLS, _B_NEIGHBOURS, _B_GROUPS,
        _B_GROUP_ARGS, _B_LIST_REFS, _B_COUNTERS, _B_DENSE_GROUPS)),
    "simulate_particle_density_wide": ("sph_density.wgsl", (
        _B_UNIFORMS, _B_SORTED, _B_CELLS, _B_GROUPS, _B_WIDE_ARGS, _B_LIST_REFS, _B_COUNTERS,
        _B_DENSE_GROUPS)),
    "simulate_particle": ("sph.wgsl", (
        _B_UNIFORMS, _B_SORTED, _B_ARGS, _B_NEIGHBOURS, _B_LIST_REFS, _B_POOL, _B_VALUES,
        _B_RELEASED, _B_SPHERES)),
    "dense_dispatch_args": ("sph.wgsl", (_B_COUNTERS, _B_DENSE_ARGS_OUT)),
    "simulate_particle_groups": ("sph.wgsl", (
        _B_UNIFORMS, _B_SORTED, _B_CELLS, _B_DENSE_GROUPS, _B_DENSE_ARGS, _B_POOL, _B_VALUES,
        _B_RELEASED, _B_SPHERES)),
    # The end of every step: released slots back to DeadList, in slot order.
    "dead_return": ("dead.wgsl", (_B_DEAD, _B_COUNTERS, _B_RELEASED)),
}

# kernel -> (entry point, its own override constants, buffers in place of the shared ones by
# binding).
_VARIANTS = {
    "simulate_particle_density_four": (
        "simulate_particle_density", {"FOUR_LANES": True}, {_B_GROUP_ARGS: "four_args"}),
}


@dataclass
class ParticleState:
    """The living particles read back from the GPU (float32, world space, SI units).

    ``index`` is each particle's ParticlePool slot (stable from emission to death). ``force``
    (internal f^p + f^v, N/m^3), ``density`` (kg/m^3) and ``pressure`` (Pa) are the values the
    last step computed from the positions it started with.
    """

    index: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    density: np.ndarray
    pressure: np.ndarray
    lifetime: np.ndarray

    def __len__(self) -> int:
        return len(self.index)


def kernel_constants(h: float) -> dict[str, float]:
    """Normalisations of the kernels for support ``h`` (m), in float64 (SPEC section 2)."""
    return {
        "poly6": 315.0 / (64.0 * math.pi * h**9),
        "spiky_grad": 45.0 / (math.pi * h**6),
        "visc_lap": 45.0 / (math.pi * h**6),
    }


def released_words(capacity: int) -> int:
    """u32 words of the release marks, a bit per ParticlePool slot."""
    return -(-capacity // 32)


def dispatch_size(count: int) -> tuple[int, int, int]:
    """Workgroups covering ``count`` invocations, folded into y past WebGPU's 65535 per axis
    (the shaders' ``linear_index`` unfolds it)."""
    groups = -(-count // SIM_WORKGROUP)
    if groups <= MAX_GROUPS_X:
        return (groups, 1, 1)
    return (MAX_GROUPS_X, -(-groups // MAX_GROUPS_X), 1)


class Simulation:
    """SPH smoke on the GPU (Müller et al. 2003 with the seed's parameters).

    ``device=None`` uses the project's adapter choice (:func:`pywgsmoke.gpu.get_device`).
    Buffers stay on the GPU: ``particle_buffer`` (ParticlePool, ``layout.PARTICLE_DTYPE`` per
    slot, a slot is alive iff its lifetime > 0) is what the renderer reads.
    """

    #: Cells of at least this many particles (8 or more) are searched in wide groups of eight
    #: (sph_density.wgsl; the same sums either way). Tests set it high to compare the paths;
    #: set_params applies a change.
    wide_cell: int = 10

    def __init__(self, params: SimParams | None = None, device=None):
        self.params = params if params is not None else SimParams()
        if not isinstance(self.params, SimParams):
            raise ValueError(f"params={params!r}: must be a SimParams")
        self.device = device if device is not None else gpu.get_device()
        self.capacity = self.params.max_particles
        self._check_device_limits()
        self._uniform_base = None  # (params, SimUniforms) made from them; see _uniforms

        from .sort import BitonicSorter

        self.sorter = BitonicSorter(self.device, self.capacity)
        self._make_buffers()
        self._make_kernels()
        self._clock = EmissionClock(
            self.params.emit_rate, len(self._emit_points), self.capacity
        )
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
        if pool_bytes > limit:
            raise ValueError(
                f"max_particles={self.capacity}: needs {pool_bytes} bytes per particle buffer, "
                f"the device allows {limit} (at most {limit // PARTICLE_DTYPE.itemsize} particles)"
            )
        cell_bytes = 4 * (self.params.num_cells + 1)
        if cell_bytes > limit:
            raise ValueError(
                f"grid of {self.params.num_cells} cells needs {cell_bytes} bytes, the device "
                f"allows {limit}: enlarge smoothing_radius or shrink the domain"
            )

    def _make_buffers(self) -> None:
        dev, n = self.device, self.capacity

        def args(label):  # indirect dispatch arguments written on the GPU
            return gpu.storage_buffer(dev, DISPATCH_ARGS_DTYPE.itemsize, label=label,
                                      extra_usage=wgpu.BufferUsage.INDIRECT)

        self.buffers = {
            "uniforms": dev.create_buffer(
                label="SimUniforms", size=SIM_UNIFORMS_DTYPE.itemsize,
                usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST),
            "pool": gpu.storage_buffer(dev, n * PARTICLE_DTYPE.itemsize, label="ParticlePool",
                                       extra_usage=wgpu.BufferUsage.VERTEX),
            "sorted": gpu.storage_buffer(dev, n * SORTED_DTYPE.itemsize,
                                         label="ParticlePoolSorted"),
            "dead_list": gpu.storage_buffer(dev, 4 * n, label="DeadList"),
            "grid_keys": gpu.storage_buffer(dev, 4 * n, label="GridList.keys"),
            "grid_values": gpu.storage_buffer(dev, 4 * n, label="GridList.values"),
            "counters": gpu.storage_buffer(dev, COUNTERS_DTYPE.itemsize, label="Counters"),
            "args": args("DispatchArgs"),
            # Density groups (up to 2 GROUP_SIZE particles of a cell or a pair of cells;
            # grid.wgsl: grid_order_copy) in three lists: n entries for the groups of more
            # than GROUP_SIZE from the front and the others from the back, then n / 4 for the
            # wide groups (enough for cells of wide_cell >= 2 GROUP_SIZE particles).
            "groups": gpu.storage_buffer(dev, 4 * (n + -(-n // 4)), label="DensityGroups"),
            # Per sorted particle, its reference into the neighbour list (the density pass
            # writes it, the force pass reads it; layout.LIST_SLOTS).
            "list_refs": gpu.storage_buffer(dev, 8 * n, label="NeighbourListRefs"),
            # The density groups whose list did not fit, and the dispatches over them.
            "dense_groups": gpu.storage_buffer(dev, 4 * n, label="DenseGroups"),
            "dense_args": args("DenseGroups.args"),
            "wide_args": args("DensityGroups.wide_args"),
            "group_args": args("DensityGroups.args"),
            "four_args": args("DensityGroups.four_args"),
            # Per slot (cell, rank in the cell) of the counting build, and the GridList
            # values before each cell is ordered (grid_counting.wgsl, grid.wgsl).
            "slot_cell": gpu.storage_buffer(dev, 8 * n, label="GridCount.slot_cell"),
            "unordered": gpu.storage_buffer(dev, 4 * n, label="GridList.unordered"),
            # A bit per slot, set when the slot is released during a step (release.wgsl;
            # dead.wgsl clears them when it returns the slots).
            "released": gpu.storage_buffer(dev, 4 * released_words(n), label="Released"),
        }
        # The dispatch over the slots in use (Counters.high_water), one invocation a slot:
        # emit_reserve and _write_state keep it (emit.wgsl).
        self.buffers["pool_args"] = gpu.storage_buffer(
            dev, DISPATCH_ARGS_DTYPE.itemsize, label="PoolArgs",
            extra_usage=wgpu.BufferUsage.INDIRECT)
        self._make_scene_buffers()
        self.particle_buffer = self.buffers["pool"]
        self.counters_buffer = self.buffers["counters"]

    def _make_scene_buffers(self) -> None:
        """The buffers whose size follows the parameters: grid cells, spheres, emitter, the
        neighbour list."""
        dev, p, n = self.device, self.params, self.capacity
        limits = dev.limits
        list_bytes = 16 * LIST_SLOTS * n
        fits = list_bytes <= min(
            limits["max-storage-buffer-binding-size"], limits["max-buffer-size"])
        #: The force pass reads a neighbour list written by the density pass, when the list
        #: fits the device's buffer limit (LIST_SLOTS vec4 a particle); otherwise it
        #: searches the grid again. Same sums either way.
        self.neighbour_list = p.neighbour_list and fits
        self.buffers["neighbours"] = gpu.storage_buffer(
            dev, list_bytes if self.neighbour_list else 16, label="Neighbours")
        self._emit_points = disc_lattice(p.emitter_radius, p.lattice_spacing)
        points4 = np.zeros((len(self._emit_points), 4), np.float32)
        points4[:, :2] = self._emit_points
        # A uniform buffer of MAX_SPHERES: every invocation reads the same sphere at a time,
        # and a uniform load is one load where a storage load is one per SIMD lane on
        # llvmpipe.
        spheres = np.zeros(MAX_SPHERES, SPHERE_DTYPE)
        for i, (center, radius) in enumerate(p.spheres):
            spheres[i] = (center, radius)
        self.buffers["cell_counts"] = gpu.storage_buffer(dev, 4 * p.num_cells,
                                                         label="GridCount.cell_counts")
        # The StartIndexList: num_cells + 1 starts (the counting build's prefix sum and its
        # total), so that cell c holds starts[c] .. starts[c + 1].
        self.buffers["cell_starts"] = gpu.storage_buffer(dev, 4 * (p.num_cells + 1),
                                                         label="StartIndexList")
        self._scan = PrefixScan(dev, p.num_cells, self.buffers["cell_counts"],
                                self.buffers["cell_starts"])
        self.buffers["spheres"] = dev.create_buffer_with_data(
            label="Spheres", data=spheres.tobytes(), usage=wgpu.BufferUsage.UNIFORM)
        self.buffers["emit_points"] = gpu.upload(dev, points4, label="EmitterLattice")

    def _make_kernels(self) -> None:
        b = self.buffers
        by_binding = {
            _B_UNIFORMS: b["uniforms"], _B_POOL: b["pool"], _B_SORTED: b["sorted"],
            _B_DEAD: b["dead_list"], _B_KEYS: b["grid_keys"], _B_VALUES: b["grid_values"],
            _B_CELLS: b["cell_starts"], _B_COUNTERS: b["counters"], _B_ARGS: b["args"],
            _B_SPHERES: b["spheres"], _B_EMIT_POINTS: b["emit_points"], _B_ARGS_OUT: b["args"],
            _B_CELL_COUNTS: b["cell_counts"],
            _B_SLOT_CELL: b["slot_cell"], _B_UNORDERED: b["unordered"],
            _B_RELEASED: b["released"],
            _B_NEIGHBOURS: b["neighbours"], _B_LIST_REFS: b["list_refs"],
            _B_DENSE_GROUPS: b["dense_groups"], _B_DENSE_ARGS: b["dense_args"],
            _B_DENSE_ARGS_OUT: b["dense_args"], _B_POOL_ARGS: b["pool_args"],
            _B_WIDE_ARGS: b["wide_args"], _B_WIDE_ARGS_OUT: b["wide_args"],
            _B_GROUPS: b["groups"], _B_GROUP_ARGS: b["group_args"],
            _B_GROUP_ARGS_OUT: b["group_args"], _B_FOUR_ARGS_OUT: b["four_args"],
        }
        self._check_wide_cell()
        # The switches of common.wgsl, as pipeline constants (made again with the parameters).
        p = self.params
        constants = {"OPEN_TOP": p.open_top, "CLAMP_PRESSURE": p.clamp_pressure,
                     "NEIGHBOUR_LIST": self.neighbour_list, "SPHERE_COUNT": len(p.spheres),
                     "WIDE_CELL": self.wide_cell}
        self._kernels = {}
        for kernel, (file, bindings) in _KERNELS.items():
            entry, own, swapped = _VARIANTS.get(kernel, (kernel, {}, {}))
            pipeline = gpu.compute_pipeline(self.device, file, entry, {**constants, **own})
            buffers = {k: b[swapped[k]] if k in swapped else by_binding[k] for k in bindings}
            self._kernels[kernel] = (pipeline, gpu.bind_group(self.device, pipeline, 0, buffers))

    def _check_wide_cell(self) -> None:
        # The wide groups' list has room for n / 4 (a cell of s >= 8 particles has
        # ceil(s / 8) <= s / 4 groups).
        w = self.wide_cell
        if isinstance(w, bool) or not isinstance(w, int) or not 2 * GROUP_SIZE <= w < 1 << 31:
            raise ValueError(f"wide_cell={w!r}: must be an integer in [{2 * GROUP_SIZE}, 2^31)")

    def _uniforms(self, dt: float, emission: EmissionStep) -> np.ndarray:
        """SimUniforms for one step: the parameters' part made once per set of parameters
        (a numpy struct of 40 fields and the emitter's basis cost 0.1 ms a step), the step's
        own fields filled in."""
        p = self.params
        if self._uniform_base is None or self._uniform_base[0] is not p:
            u = np.zeros((), SIM_UNIFORMS_DTYPE)
            h = p.smoothing_radius
            axis, eu, ev = disc_basis(p.emit_velocity)
            u["domain_min"], u["domain_max"] = p.domain_min, p.domain_max
            u["cell_size"], u["particle_mass"] = p.cell_size, p.particle_mass
            u["cell_reach"] = p.cells_per_h
            u["air_drag"] = p.air_drag
            u["grid_dims"], u["num_cells"] = p.grid_dims, p.num_cells
            u["gravity"], u["wind"] = p.gravity, p.wind
            u["rest_density"], u["stiffness"] = p.rest_density, p.stiffness
            u["viscosity"] = p.viscosity
            u["buoyancy"], u["restitution"] = p.buoyancy, p.restitution
            u["h"], u["h2"] = h, h * h
            for name, value in kernel_constants(h).items():
                u[name] = value
            u["capacity"] = self.capacity
            u["emitter_center"], u["emitter_radius"] = p.emitter_position, p.emitter_radius
            u["emitter_velocity"], u["emit_jitter"] = p.emit_velocity, p.emit_jitter
            u["emitter_u"], u["emitter_v"] = eu, ev
            u["lifetime"], u["lifetime_jitter"] = p.lifetime, p.lifetime_jitter
            u["seed"] = p.seed & 0xFFFFFFFF
            u["emit_layer_points"] = len(self._emit_points)
            u["emit_spacing"] = p.lattice_spacing
            self._uniform_base = (p, u)
        u = self._uniform_base[1].copy()
        u["dt"] = dt
        u["emit_count"], u["emit_serial"] = emission.count, emission.serial & 0xFFFFFFFF
        u["emit_age0"] = emission.age0
        u["emit_layer_interval"] = min(emission.interval, 3.0e38)
        return u

    def set_params(self, params: SimParams) -> None:
        """Change parameters live (a parameter panel, a scripted scene); the particles stay.

        Everything may change but ``max_particles`` (make a new Simulation for that). A new
        domain or smoothing radius rebuilds the grid; particles outside the new domain
        return to the DeadList at the next step.
        """
        if not isinstance(params, SimParams):
            raise ValueError(f"params={params!r}: must be a SimParams")
        self._check_wide_cell()
        if params.max_particles != self.capacity:
            raise ValueError(
                f"max_particles={params.max_particles}: a running simulation keeps its "
                f"capacity {self.capacity}; create a new Simulation instead")
        old = self.params
        self.params = params
        try:
            self._check_device_limits()
        except ValueError:
            self.params = old
            raise
        self._make_scene_buffers()
        self._make_kernels()
        since, serial = self._clock.since_layer, self._clock.serial
        self._clock = EmissionClock(params.emit_rate, len(self._emit_points), self.capacity)
        self._clock.since_layer = min(since, self._clock.interval)
        self._clock.serial = serial

    # ----------------------------------------------------------------------------------------
    # State

    def reset(self) -> None:
        """Empty pool: every slot dead, emission clock back to zero."""
        self._write_state(0, None, None, None)

    def set_particles(self, position, velocity, lifetime) -> None:
        """Replace the pool: particle i goes to slot i, every other slot is dead.

        ``position`` and ``velocity`` are (n, 3) (world m, m/s), ``lifetime`` (n,) seconds > 0;
        n <= max_particles. Resets the emission clock.
        """
        pos = _as_array("position", position, (None, 3))
        n = len(pos)
        vel = _as_array("velocity", velocity, (n, 3))
        life = _as_array("lifetime", lifetime, (n,))
        if n > self.capacity:
            raise ValueError(f"set_particles: {n} particles, max_particles is {self.capacity}")
        if n and not (life > 0).all():
            bad = life[~(life > 0)][0]
            raise ValueError(f"lifetime contains {bad}: every lifetime must be > 0 s")
        self._write_state(n, pos, vel, life)

    def _write_state(self, n, pos, vel, life) -> None:
        pool = np.zeros(self.capacity, PARTICLE_DTYPE)
        if n:
            pool["position"][:n], pool["velocity"][:n], pool["lifetime"][:n] = pos, vel, life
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
        submission, no readback. ``timer`` (a PassTimer after ``begin()``) times each stage."""
        self.run_stages(STAGES, dt, timer)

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
        """Record and submit the given stages (a subsequence of STAGES, in order) as one step.

        ``step`` runs them all; tests run single stages on prepared buffers.
        """
        dt = self._check_dt(dt)
        unknown = [s for s in stages if s not in STAGES]
        if unknown:
            raise ValueError(f"unknown stage(s) {unknown}; stages are {list(STAGES)}")
        emission = self._clock.advance(dt) if "emit_particle" in stages else EmissionStep(
            0, self._clock.serial, 0.0, math.inf)
        self.device.queue.write_buffer(
            self.buffers["uniforms"], 0, self._uniforms(dt, emission).tobytes())
        encoder = self.device.create_command_encoder(label="simulation step")
        self._emission = emission
        rec = gpu.PassRecorder(encoder, timer)
        # The lists this step fills start empty (Counters, from `groups` on).
        rec.clear_buffer(self.buffers["counters"], counters_offset("groups"), 16)
        for stage in stages:
            getattr(self, f"_{stage}")(rec)
        self._return_released(rec)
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

    def _dispatch(self, rec, entry: str, groups=None, indirect: bool | str = False):
        pipeline, group = self._kernels[entry]
        # indirect=True: over the particles in the grid; a buffer name: its own args.
        args = (self.buffers["args" if indirect is True else indirect], 0) if indirect else None
        rec.dispatch(entry, pipeline, group, groups, args)

    def _emit_particle(self, rec):
        count = self._emission.count
        if count == 0:
            return
        self._dispatch(rec, "emit_reserve", (1, 1, 1))
        self._dispatch(rec, "emit_particle", dispatch_size(count))

    # Stages 2-4 have two implementations (SimParams.grid_sort): the seed's bitonic sort of
    # the GridList, and a counting sort (count per cell, prefix sum, scatter). Both end in the
    # same grid_particle_find_start, which orders each cell by slot first: the GridList,
    # StartIndexList, ParticlePoolSorted and DispatchArgs come out identical, every run.

    def _grid_particle_divide(self, rec):
        if self.params.grid_sort == "counting":
            rec.clear_buffer(self.buffers["cell_counts"])
            self._dispatch(rec, "grid_count_divide", indirect="pool_args")
            return
        rec.clear_buffer(self.buffers["counters"], counters_offset("grid"), 4)
        self._dispatch(rec, "grid_particle_divide", indirect="pool_args")

    def _sort_grid(self, rec):
        if self.params.grid_sort == "counting":
            self._scan.encode(rec)
            # The scan is the StartIndexList already; its total is the last entry.
            total, offset = self._scan.total
            rec.copy_buffer_to_buffer(
                total, offset, self.buffers["counters"], counters_offset("grid"), 4)
            rec.copy_buffer_to_buffer(
                total, offset, self.buffers["cell_starts"], 4 * self.params.num_cells, 4)
            return
        rec.close()
        self.sorter.encode(
            rec.encoder, self.buffers["grid_keys"], self.buffers["grid_values"],
            (self.buffers["counters"], counters_offset("grid")), timer=rec.timer)

    def _grid_particle_find_start(self, rec):
        counting = self.params.grid_sort == "counting"
        # grid_order_copy orders each cell from the GridList values in `unordered`: the
        # counting build's scatter writes them there, the bitonic build's are copied.
        if counting:  # its prefix sum is the StartIndexList already
            self._dispatch(rec, "grid_scatter", indirect="pool_args")
        else:
            rec.clear_buffer(self.buffers["cell_starts"])
            self._dispatch(rec, "grid_particle_find_start", indirect="pool_args")
            rec.copy_buffer_to_buffer(
                self.buffers["grid_values"], 0, self.buffers["unordered"], 0, 4 * self.capacity)
        # The grid build's passes run over the slots in use (at least the particles in the
        # grid) and stop at Counters.grid: DispatchArgs over the grid's particles, for the
        # force passes, come with the groups' (a dispatch of its own costs 0.03-0.05 ms on
        # lavapipe whatever it does).
        self._dispatch(rec, "grid_order_copy", indirect="pool_args")
        self._dispatch(rec, "group_dispatch_args", (1, 1, 1))

    def _simulate_particle_density(self, rec):
        self._dispatch(rec, "simulate_particle_density", indirect="group_args")
        self._dispatch(rec, "simulate_particle_density_four", indirect="four_args")
        self._dispatch(rec, "simulate_particle_density_wide", indirect="wide_args")

    def _simulate_particle(self, rec):
        # The force and the integration: over the neighbour lists, then by grid search for the
        # groups whose list did not fit.
        self._dispatch(rec, "simulate_particle", indirect=True)
        self._dispatch(rec, "dense_dispatch_args", (1, 1, 1))
        self._dispatch(rec, "simulate_particle_groups", indirect="dense_args")

    def _return_released(self, rec):
        """The slots released by this step's stages back to DeadList, in slot order."""
        self._dispatch(rec, "dead_return", (1, 1, 1))


def _as_array(name: str, value, shape) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be an array of numbers") from None
    expected = tuple(len(arr) if s is None and arr.ndim else s for s in shape)
    if arr.ndim != len(shape) or arr.shape != expected:
        want = "x".join("n" if s is None else str(s) for s in shape)
        raise ValueError(f"{name}: shape {arr.shape}, expected ({want})"
                         + (f" with n={expected[0]}" if shape[0] is not None else ""))
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: contains NaN or inf")
    return arr.astype(np.float32)
