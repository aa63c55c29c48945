"""SimParams: every parameter of the simulation.

Units are SI throughout; positions and directions are world space (metres, +y up). The
defaults are a plume that moves like smoke: SPH with the original report's "steam"
parameters (Kelager 2006 / OpenTissue), lifted by heat that cools, carried by the air's drag,
gusts and turbulence, thinning as it ages, from a continuous source near the floor of an open
box with two spheres in its way. ``SimParams.seed_model()`` is the report's model and scene
exactly: every extension off, the closed box, the lattice emitter.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace

import numpy as np

from ..errors import ParameterError
from ..typecheck import field_checks, is_integer, is_number

Vec3 = tuple[float, float, float]
#: Obstacles: ((x, y, z), radius) each.
Spheres = tuple[tuple[Vec3, float], ...]
#: An emitter's bursts: (time s, count) each.
Bursts = tuple[tuple[float, int], ...]
#: An emitter's path: keyframes (time s, x, y, z m).
Path = tuple[tuple[float, float, float, float], ...]

#: Most sphere obstacles a scene may hold: the simulation tests every particle against each,
#: and the renderer's uniform block holds them all (wgsl/sim/common.wgsl and
#: wgsl/render/frame.wgsl declare the same limit; tests/test_layout.py checks both).
MAX_SPHERES = 16
#: Most grid cells (StartIndexList entries, 4 bytes each).
MAX_CELLS = 1 << 24
#: Grid build methods (SimParams.grid_sort).
GRID_SORTS = ("counting", "bitonic")
#: SPH paths (SimParams.sph_path; pywgsmoke.sim.sph).
SPH_PATHS = ("auto", "plain", "lanes")
#: Emission patterns (SimParams.emit_pattern).
EMIT_PATTERNS = ("lattice", "stream")
#: Most emitters a scene may hold (SimParams.emitters; one emission dispatch serves all).
MAX_EMITTERS = 16
#: Emitter shapes (Emitter.shape).
EMITTER_SHAPES = ("disc", "sphere", "box")
#: Materials a particle can be made of (Emitter.material; a particle's ``material`` field is
#: the index): the scene's smoke colour, white steam, dark soot, and fire (glowing while hot,
#: soot once cool).
MATERIALS = ("smoke", "steam", "soot", "fire")
#: Largest accepted time step, s. Above 0.01 s the seed's parameters oscillate and blow apart.
MAX_DT = 0.1
#: Largest emission seed: the GPU's random stream takes it as a u32.
MAX_SEED = (1 << 32) - 1


def _default_spheres():
    # In the plume's way: the rising smoke wraps the lower sphere, off its axis, and meets the
    # upper one where it has spread.
    return (((0.12, 0.85, 0.0), 0.15), ((-0.35, 1.6, 0.2), 0.14))


@dataclass(frozen=True)
class Emitter:
    """One source of smoke (SimParams.emitters; the scene file's ``[[emitters]]``). World
    space, SI units.

    - ``shape``: "disc" (perpendicular to ``velocity``, of ``radius``), "sphere" (a ball of
      ``radius``) or "box" (half-extents ``size``), centred on ``position``.
    - ``velocity`` (m/s) plus ``outward`` (m/s away from the centre: an explosion's burst),
      then tilted at random within a cone of half-angle ``spread`` (degrees).
    - ``rate`` particles a second, continuously, and ``bursts``: (time s, count) pairs, each
      emitting ``count`` particles at once at that simulated time (a burst larger than the free
      slots is cut; Counters.dropped counts what was dropped).
    - ``temperature`` (K above ambient; negative: cooler, heavier air), ``material`` (one of
      MATERIALS), ``lifetime`` +- ``lifetime_jitter`` (s).
    - Motion: ``path``, keyframes (time s, x, y, z) the centre moves along (linear between,
      held before the first and after the last), or ``orbit_radius`` (m) and ``orbit_period``
      (s): a circle around ``position`` in the horizontal plane. A moving source leaves a trail.
    """

    shape: str = "disc"
    position: Vec3 = (0.0, 0.1, 0.0)
    radius: float = 0.2
    size: Vec3 = (0.2, 0.2, 0.2)
    velocity: Vec3 = (0.0, 0.8, 0.0)
    outward: float = 0.0
    spread: float = 8.0
    rate: float = 0.0
    bursts: Bursts = ()
    temperature: float = 0.0
    material: str = "smoke"
    lifetime: float = 16.0
    lifetime_jitter: float = 3.0
    path: Path = ()
    orbit_radius: float = 0.0
    orbit_period: float = 4.0

    def __post_init__(self):
        # Checked and normalised by annotation, as SimParams' fields are.
        for f in fields(self):
            check = _EMITTER_CHECKS[f.name]
            object.__setattr__(self, f.name, check(f.name, getattr(self, f.name)))
        if self.shape not in EMITTER_SHAPES:
            raise ParameterError(f"shape={self.shape!r}: allowed {', '.join(EMITTER_SHAPES)}")
        if self.material not in MATERIALS:
            raise ParameterError(f"material={self.material!r}: allowed {', '.join(MATERIALS)}")
        _positive("radius", self.radius)
        for i, c in enumerate(self.size):
            _positive(f"size[{i}]", c)
        _range("outward", self.outward, -100.0, 100.0)
        _range("spread", self.spread, 0.0, 180.0)
        _range("rate", self.rate, 0.0, 1e7)
        _range("temperature", self.temperature, -200.0, 5000.0)
        _positive("lifetime", self.lifetime)
        _range("lifetime_jitter", self.lifetime_jitter, 0.0, self.lifetime, high_open=True)
        _range("orbit_radius", self.orbit_radius, 0.0, 1e3)
        _positive("orbit_period", self.orbit_period)
        if self.path and self.orbit_radius > 0:
            raise ParameterError("path and orbit_radius: an emitter moves along one or the "
                                 "other")
        if self.shape == "disc" and math.hypot(*self.velocity) == 0:
            raise ParameterError(f"velocity={self.velocity}: a disc faces along its velocity, "
                                 "which must be non-zero")

    @property
    def material_index(self) -> int:
        return MATERIALS.index(self.material)

    def center_at(self, time: float) -> tuple[float, float, float]:
        """Where the centre is at ``time`` (s), world m."""
        if self.path:
            return path_point(self.path, time)
        if self.orbit_radius > 0:
            angle = 2.0 * math.pi * time / self.orbit_period
            x, y, z = self.position
            return (x + self.orbit_radius * math.cos(angle), y,
                    z + self.orbit_radius * math.sin(angle))
        return self.position

    def replace(self, **changes) -> Emitter:
        return replace(self, **changes)


def path_point(path, time: float) -> tuple[float, float, float]:
    """The point (world m) keyframes ``path`` ((time s, x, y, z) each) give at ``time``: linear
    between keyframes, the first before them and the last after."""
    times = [k[0] for k in path]
    return tuple(float(np.interp(time, times, [k[1 + a] for k in path])) for a in range(3))


def path_velocity(path, time: float) -> tuple[float, float, float]:
    """The velocity (m/s) along ``path`` at ``time``: that of the segment it is in, 0 outside
    the keyframes."""
    for (t0, *p0), (t1, *p1) in zip(path, path[1:]):
        if t0 <= time < t1:
            return tuple((b - a) / (t1 - t0) for a, b in zip(p0, p1))
    return (0.0, 0.0, 0.0)


#: Several emitters (SimParams.emitters).
Emitters = tuple[Emitter, ...]


#: The original report's model and scene (SimParams.seed_model): every field a default may
#: differ in, at the report's value.
SEED_MODEL = dict(
    rest_density=0.59, particle_mass=5e-5, smoothing_radius=0.06, stiffness=4.0,
    viscosity=0.01, buoyancy=5.0, gravity=(0.0, -9.81, 0.0), dt=0.005,
    domain_min=(-0.6, 0.0, -0.6), domain_max=(0.6, 1.5, 0.6), open_top=False, restitution=0.3,
    clamp_pressure=True, air_drag=0.0, wind=(0.0, 0.0, 0.0),
    spheres=(((-0.05, 0.5, 0.03), 0.12), ((0.12, 0.95, -0.06), 0.1)),
    emitter_position=(0.0, 0.08, 0.0), emitter_radius=0.1, emit_rate=240.0,
    emit_velocity=(0.0, 0.5, 0.0), emit_jitter=0.1, lifetime=40.0, lifetime_jitter=5.0,
    emit_spacing=None,
    emit_temperature=0.0, cooling=0.0, wind_velocity=(0.0, 0.0, 0.0), gust=0.0,
    turbulence=0.0, emit_pattern="lattice", emit_spread=0.0, dissipation=0.0,
)


@dataclass(frozen=True)
class SimParams:
    """Simulation parameters. Construct with keywords; every field has a default.

    Invalid values raise ParameterError (a ValueError) naming the field, its value and the
    allowed range or type, before anything reaches the GPU. Every field's type is checked from
    its annotation: booleans must be bools, integers ints, strings strings.
    """

    max_particles: int = 32768
    """ParticlePool capacity (slots)."""
    rest_density: float = 0.59
    """rho0, kg/m^3."""
    particle_mass: float = 5e-5
    """m, kg (all particles)."""
    smoothing_radius: float = 0.06
    """h, m: kernel support and grid cell size."""
    stiffness: float = 4.0
    """k of eq. 6, J. Larger values make the simulation fail (seed)."""
    viscosity: float = 0.01
    """mu of eq. 8, Pa s."""
    buoyancy: float = 0.0
    """b of eq. 9: f_b = b (rho - rho0) g. Replaces gravity (no rho g term). The seed's
    model has 5; the default lifts smoke by its heat instead (emit_temperature), since this
    term lifts any sparse particle at up to 30 m/s^2, hot or cold (docs/physics.md)."""
    gravity: Vec3 = (0.0, -9.81, 0.0)
    """g, m/s^2; only enters through buoyancy."""
    dt: float = 0.005
    """Default time step, s (the seed's maximum)."""
    domain_min: Vec3 = (-1.0, 0.0, -1.0)
    """Lower corner of the box, the grid and the domain, world m."""
    domain_max: Vec3 = (1.0, 3.0, 1.0)
    """Upper corner, world m."""
    open_top: bool = True
    """True: the box has no lid and particles rising above domain_max.y are returned to
    DeadList. False: the lid reflects them like the other walls."""
    restitution: float = 0.3
    """Fraction of the normal velocity kept (reversed) on hitting a wall or a sphere, 0..1."""
    clamp_pressure: bool = True
    """True: p = max(k (rho - rho0), 0), no attraction between sparse particles (see
    docs/physics.md). False: eq. 6 as written, negative pressures included."""
    air_drag: float = 2.0
    """Drag toward the local air velocity (wind_velocity, gusts and turbulence), 1/s: an extra
    acceleration air_drag (v_air - v). 0 (the seed's model)
    is none; a few per second calms the fast rise of sparse smoke (docs/physics.md)."""
    wind: Vec3 = (0.0, 0.0, 0.0)
    """External force density added to every particle's force, N/m^3; (0, 0, 0) is none."""
    # Beyond the seed's model: the default of each field below is the seed's (seed_model()).
    emit_temperature: float = 60.0
    """Temperature of emitted smoke above the ambient air, K. Hot smoke rises by Boussinesq
    buoyancy, a = -g thermal_expansion T', beside the seed's density buoyancy."""
    cooling: float = 0.5
    """Rate at which smoke cools toward the ambient air, 1/s: T' decays as exp(-cooling t)."""
    thermal_expansion: float = 1.0 / 300.0
    """beta of the Boussinesq buoyancy, 1/K (air: about 1 / T_ambient)."""
    wind_velocity: Vec3 = (0.0, 0.0, 0.0)
    """The ambient air's velocity, m/s, toward which air_drag pulls the smoke."""
    gust: float = 0.15
    """Amplitude of the gusts added to wind_velocity, m/s: horizontal, smooth in time, the
    same for a seed."""
    gust_period: float = 5.0
    """Typical time from one gust to the next, s."""
    turbulence: float = 0.3
    """Speed of the air's turbulence, m/s: a curl-noise field (divergence-free), evolving in
    time, added to the air velocity air_drag pulls toward; 0 is none."""
    turbulence_scale: float = 0.35
    """Size of the turbulence's eddies, m."""
    turbulence_period: float = 2.0
    """Time in which the turbulence field changes into a new one, s."""
    emit_pattern: str = "stream"
    """"lattice": whole layers of a square lattice over the emitter disc, one layer interval
    apart (the seed's); "stream": a continuous stream, each particle at a random point of the
    disc and a random moment of the step, at the same mean rate."""
    emit_spread: float = 8.0
    """Half-angle of the cone of emitted velocities around emit_velocity, degrees ("stream")."""
    dissipation: float = 0.2
    """Rate at which the visible smoke thins, 1/s: a particle's smoke amount is
    exp(-dissipation age) (the renderer's opacity)."""
    spheres: Spheres = field(default_factory=_default_spheres)
    """Obstacles: ((x, y, z), radius) each, world m (at most MAX_SPHERES). A running
    Simulation can move them (Simulation.move_sphere)."""
    sphere_paths: tuple[Path, ...] = ()
    """Keyframes (time s, x, y, z m) a sphere's centre moves along, index by index with
    ``spheres`` (an empty path, or none: the sphere stays); the sphere pushes the smoke with
    its velocity along the path (linear between keyframes, held outside them)."""
    emitters: Emitters = ()
    """Several sources (Emitter each, at most MAX_EMITTERS), in place of the single emitter
    the emitter_* and emit_* fields describe; empty: that single emitter."""
    emitter_position: Vec3 = (0.0, 0.1, 0.0)
    """Centre of the emitter disc, world m."""
    emitter_radius: float = 0.2
    """Radius of the emitter disc, m. The disc is perpendicular to emit_velocity."""
    emit_rate: float = 1300.0
    """Particles per second; 0 switches emission off. The rate that keeps emitted smoke at
    rest spacing is SimParams.rest_emit_rate()."""
    emit_velocity: Vec3 = (0.0, 0.8, 0.0)
    """Initial velocity of emitted particles, m/s (must be non-zero while emitting)."""
    emit_jitter: float = 0.1
    """Random position offset of emitted particles, as a fraction of the lattice spacing, 0..1."""
    lifetime: float = 16.0
    """Lifetime of an emitted particle, s."""
    lifetime_jitter: float = 3.0
    """Emitted lifetimes are uniform in lifetime +- lifetime_jitter, s."""
    emit_spacing: float | None = None
    """Lattice spacing of emitted particles, m; None: the rest spacing (m / rho0)^(1/3)."""
    seed: int = 0
    """Seed of the emission's random stream (same seed, same particles)."""
    cells_per_h: int = 1
    """Grid cells per smoothing radius along each axis (1..3): the cell edge is
    smoothing_radius / cells_per_h. Smaller cells let the neighbour search skip more
    particles that are out of reach, at the cost of more cells; see docs/benchmarks.md."""
    neighbour_list: bool = True
    """The density pass lists each particle's neighbours for the force pass (96 bytes a
    particle), which then visits only pairs within h; a particle whose list does not fit, or
    a pool too big for one list buffer, searches the grid again.
    False always searches the grid twice. Same sums either way; see docs/benchmarks.md."""
    grid_sort: str = "counting"
    """How the grid is built each step: "counting" (atomic counts per cell, a prefix sum and
    a scatter) or "bitonic" (the seed's sort of the GridList). Same result; see
    docs/benchmarks.md for which is faster."""

    sph_path: str = "auto"
    """How the SPH passes run: "plain" (a particle an invocation, the GPU's way), "lanes" (up
    to eight particles of a cell in one invocation's vec4 lanes, with a neighbour list: what
    CPU adapters such as lavapipe run fastest) or "auto" (lanes on a CPU adapter, plain on
    any other). The same sums either way; see docs/physics.md."""
    wide_cell: int = 10
    """Lane path: cells of at least this many particles (8 or more) are searched in wide
    groups of eight without a neighbour list. The same sums either way; only the speed
    changes (docs/benchmarks.md)."""

    def __post_init__(self):
        # Checked and normalised by annotation (tuples of floats, plain ints and floats), so
        # params are hashable and printable and a new field is checked like the others.
        for f in fields(self):
            object.__setattr__(self, f.name, _FIELD_CHECKS[f.name](f.name, getattr(self, f.name)))
        self._validate()

    # ----------------------------------------------------------------------------------------
    def _validate(self) -> None:
        _int_range("max_particles", self.max_particles, 1, 1 << 26)
        _positive("rest_density", self.rest_density)
        _positive("particle_mass", self.particle_mass)
        _positive("smoothing_radius", self.smoothing_radius)
        _positive("stiffness", self.stiffness)
        _range("viscosity", self.viscosity, 0.0, math.inf)
        _range("buoyancy", self.buoyancy, -math.inf, math.inf)
        _range("dt", self.dt, 0.0, MAX_DT, low_open=True)
        _range("restitution", self.restitution, 0.0, 1.0)
        _range("air_drag", self.air_drag, 0.0, 1000.0)
        _range("emit_temperature", self.emit_temperature, -200.0, 5000.0)
        _range("cooling", self.cooling, 0.0, 1000.0)
        _range("thermal_expansion", self.thermal_expansion, 0.0, 1.0)
        _range("gust", self.gust, 0.0, 100.0)
        _positive("gust_period", self.gust_period)
        _range("turbulence", self.turbulence, 0.0, 100.0)
        _range("turbulence_scale", self.turbulence_scale, 1e-3, 1e3)
        _positive("turbulence_period", self.turbulence_period)
        if self.emit_pattern not in EMIT_PATTERNS:
            raise ParameterError(f"emit_pattern={self.emit_pattern!r}: allowed "
                                 f"{', '.join(EMIT_PATTERNS)}")
        _range("emit_spread", self.emit_spread, 0.0, 90.0)
        _range("dissipation", self.dissipation, 0.0, 1000.0)
        _range("emitter_radius", self.emitter_radius, 0.0, math.inf, low_open=True)
        _range("emit_rate", self.emit_rate, 0.0, 1e7)
        _range("emit_jitter", self.emit_jitter, 0.0, 1.0)
        _positive("lifetime", self.lifetime)
        _range("lifetime_jitter", self.lifetime_jitter, 0.0, self.lifetime, high_open=True)
        _int_range("cells_per_h", self.cells_per_h, 1, 3)
        if self.grid_sort not in GRID_SORTS:
            raise ParameterError(
                f"grid_sort={self.grid_sort!r}: allowed {', '.join(GRID_SORTS)}")
        if self.sph_path not in SPH_PATHS:
            raise ParameterError(f"sph_path={self.sph_path!r}: allowed {', '.join(SPH_PATHS)}")
        # The wide groups' list has room for n / 4 (a cell of s >= 8 particles has
        # ceil(s / 8) <= s / 4 groups).
        _int_range("wide_cell", self.wide_cell, 8, (1 << 31) - 1)
        if self.emit_spacing is not None:
            _positive("emit_spacing", self.emit_spacing)
        _int_range("seed", self.seed, 0, MAX_SEED)
        for axis in range(3):
            lo, hi = self.domain_min[axis], self.domain_max[axis]
            if not lo < hi:
                raise ParameterError(
                    f"domain_min={self.domain_min}, domain_max={self.domain_max}: "
                    f"min must be < max on every axis ({'xyz'[axis]}: {lo} >= {hi})"
                )
        cells = self.grid_dims
        if cells[0] * cells[1] * cells[2] > MAX_CELLS:
            raise ParameterError(
                f"domain / smoothing_radius gives {cells[0]}x{cells[1]}x{cells[2]} grid cells: "
                f"at most {MAX_CELLS} allowed (enlarge smoothing_radius, lower cells_per_h or "
                "shrink the domain)"
            )
        if len(self.spheres) > MAX_SPHERES:
            raise ParameterError(f"spheres: {len(self.spheres)} given, at most {MAX_SPHERES}")
        for i, (center, radius) in enumerate(self.spheres):
            # The farthest corner of the box inside the sphere: every particle would be pushed
            # to the sphere's surface, outside the box, and none could ever move.
            far = math.sqrt(sum(max(abs(lo - c), abs(hi - c)) ** 2
                                for c, lo, hi in zip(center, self.domain_min, self.domain_max)))
            if far <= radius:
                raise ParameterError(
                    f"spheres[{i}]: center {center}, radius {radius} covers the whole domain "
                    f"{self.domain_min}..{self.domain_max}: no particle could stay in it")
        if len(self.sphere_paths) > len(self.spheres):
            raise ParameterError(f"sphere_paths: {len(self.sphere_paths)} paths for "
                                 f"{len(self.spheres)} spheres")
        if len(self.emitters) > MAX_EMITTERS:
            raise ParameterError(
                f"emitters: {len(self.emitters)} given, at most {MAX_EMITTERS}")
        for i, e in enumerate(self.emitters):
            if not all(lo <= c < hi for c, lo, hi in zip(e.position, self.domain_min,
                                                         self.domain_max)):
                raise ParameterError(f"emitters[{i}].position={e.position}: must lie inside the "
                                     f"domain {self.domain_min}..{self.domain_max}")
        if self.emit_rate > 0 and not self.emitters:
            speed = math.sqrt(sum(c * c for c in self.emit_velocity))
            if speed == 0:
                raise ParameterError(
                    f"emit_velocity={self.emit_velocity}: must be non-zero while emit_rate > 0 "
                    "(emitted layers would stack on each other)"
                )
            if not all(
                lo <= c < hi for c, lo, hi in zip(self.emitter_position, self.domain_min,
                                                  self.domain_max)
            ):
                raise ParameterError(
                    f"emitter_position={self.emitter_position}: must lie inside the domain "
                    f"{self.domain_min}..{self.domain_max}"
                )

    @classmethod
    def seed_model(cls, **overrides) -> SimParams:
        """The original report's model and scene, with every extension beyond it off: SPH by
        its equations 2-11 with Kelager's "steam" parameters, the closed box with two spheres,
        the lattice emitter, no heat, air, turbulence or dissipation. ``overrides`` change
        single fields (validated as usual)."""
        return cls(**{**SEED_MODEL, **overrides})

    # ----------------------------------------------------------------------------------------
    @property
    def cell_size(self) -> float:
        """Grid cell edge, m."""
        return self.smoothing_radius / self.cells_per_h

    @property
    def grid_dims(self) -> tuple[int, int, int]:
        """Cells per axis."""
        return tuple(
            max(1, math.ceil((hi - lo) / self.cell_size - 1e-9))
            for lo, hi in zip(self.domain_min, self.domain_max)
        )

    @property
    def num_cells(self) -> int:
        x, y, z = self.grid_dims
        return x * y * z

    @property
    def rest_spacing(self) -> float:
        """(m / rho0)^(1/3), m: the spacing of a cubic lattice at rest number density."""
        return (self.particle_mass / self.rest_density) ** (1.0 / 3.0)

    @property
    def lattice_spacing(self) -> float:
        """The spacing emitted particles are laid out with, m."""
        return self.emit_spacing if self.emit_spacing is not None else self.rest_spacing

    @property
    def emitter_list(self) -> tuple:
        """The emitters: ``emitters``, or the single emitter of the emitter_* / emit_* fields
        as a disc Emitter."""
        if self.emitters:
            return self.emitters
        return (Emitter(
            shape="disc", position=self.emitter_position, radius=self.emitter_radius,
            velocity=self.emit_velocity, spread=self.emit_spread, rate=self.emit_rate,
            temperature=self.emit_temperature, lifetime=self.lifetime,
            lifetime_jitter=self.lifetime_jitter),)

    def rest_emit_rate(self) -> float:
        """The emit_rate (particles/s) that puts emitted smoke at rest spacing: layers one
        lattice spacing apart ("lattice"), or the rest number density rho0 / m times the
        disc's area times the speed ("stream")."""
        speed = math.sqrt(sum(c * c for c in self.emit_velocity))
        if self.emit_pattern == "stream":
            area = math.pi * self.emitter_radius**2
            return self.rest_density / self.particle_mass * area * speed
        from .emitter import disc_lattice

        points = len(disc_lattice(self.emitter_radius, self.lattice_spacing))
        return points * speed / self.lattice_spacing

    def replace(self, **changes) -> SimParams:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in fields(cls)]


# --------------------------------------------------------------------------------------------
# Validation helpers: each message names the field, the value and the allowed range.


def _finite_number(name, value):
    if not is_number(value):
        raise ParameterError(f"{name}={value!r}: must be a number")
    if not math.isfinite(value):
        raise ParameterError(f"{name}={value!r}: must be finite")
    return float(value)


def _range(name, value, lo, hi, *, low_open=False, high_open=False):
    v = _finite_number(name, value)
    ok_lo = v > lo if low_open else v >= lo
    ok_hi = v < hi if high_open else v <= hi
    if not (ok_lo and ok_hi):
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        raise ParameterError(f"{name}={value!r}: allowed range {left}{lo}, {hi}{right}")


def _positive(name, value):
    _range(name, value, 0.0, math.inf, low_open=True)


def _int_range(name, value, lo, hi):
    if not is_integer(value):
        raise ParameterError(f"{name}={value!r}: must be an integer in [{lo}, {hi}]")
    if not lo <= value <= hi:
        raise ParameterError(f"{name}={value!r}: allowed range [{lo}, {hi}]")


def _vec3(name, value) -> Vec3:
    if isinstance(value, str):
        raise ParameterError(f"{name}={value!r}: must be three numbers (x, y, z)")
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(f"{name}={value!r}: must be three numbers (x, y, z)") from None
    if len(items) != 3:
        raise ParameterError(f"{name}={value!r}: must be three numbers (x, y, z)")
    return tuple(_finite_number(f"{name}[{i}]", c) for i, c in enumerate(items))


def _spheres(name, value) -> tuple:
    if isinstance(value, str):
        raise ParameterError(f"{name}={value!r}: must be a sequence of ((x, y, z), radius)")
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(
            f"{name}={value!r}: must be a sequence of ((x, y, z), radius)") from None
    out = []
    for i, sphere in enumerate(items):
        try:
            center, radius = sphere
        except (TypeError, ValueError):
            raise ParameterError(
                f"{name}[{i}]={sphere!r}: must be ((x, y, z), radius)") from None
        center = _vec3(f"{name}[{i}].center", center)
        _positive(f"{name}[{i}].radius", radius)
        out.append((center, float(radius)))
    return tuple(out)


def _bursts(name, value) -> tuple:
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(f"{name}={value!r}: must be a sequence of (time, count)") from None
    out = []
    for i, burst in enumerate(items):
        try:
            time, count = burst
        except (TypeError, ValueError):
            raise ParameterError(f"{name}[{i}]={burst!r}: must be (time s, count)") from None
        _range(f"{name}[{i}].time", time, 0.0, 1e6)
        _int_range(f"{name}[{i}].count", count, 1, 1 << 26)
        out.append((float(time), int(count)))
    return tuple(sorted(out))


def _path(name, value) -> tuple:
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(f"{name}={value!r}: must be a sequence of (time, x, y, z)") from None
    out = []
    for i, key in enumerate(items):
        try:
            time, x, y, z = key
        except (TypeError, ValueError):
            raise ParameterError(f"{name}[{i}]={key!r}: must be (time s, x, y, z m)") from None
        out.append((_finite_number(f"{name}[{i}].time", time),
                    *_vec3(f"{name}[{i}].position", (x, y, z))))
    times = [k[0] for k in out]
    if any(b <= a for a, b in zip(times, times[1:])):
        raise ParameterError(f"{name}: keyframe times {times} must increase")
    return tuple(out)


def _emitters(name, value) -> tuple:
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(f"{name}={value!r}: must be a sequence of Emitter") from None
    for i, e in enumerate(items):
        if not isinstance(e, Emitter):
            raise ParameterError(f"{name}[{i}]={e!r}: must be an Emitter")
    return items


# Every field's check, from its annotation (pywgsmoke.typecheck); vectors and spheres also
# check their components.
_FIELD_CHECKS = field_checks(SimParams, {Vec3: _vec3, Spheres: _spheres, Emitters: _emitters,
                                         Path: _path})
_EMITTER_CHECKS = field_checks(Emitter, {Vec3: _vec3, Bursts: _bursts, Path: _path})
