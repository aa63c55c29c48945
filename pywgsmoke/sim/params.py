"""SimParams: every parameter of the simulation.

Units are SI throughout; positions and directions are world space (metres, +y up). The
defaults are a plume that moves like smoke: SPH with the original report's "steam"
parameters (Kelager 2006 / OpenTissue), lifted by heat that cools, carried by the air's drag,
gusts and turbulence, thinning as it ages, from a continuous source near the floor of an open
box with two spheres in its way. ``SimParams.report_model()`` is the report's model and scene
exactly: every extension off, the closed box, the lattice emitter.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..spec import Params, param
from ..typecheck import is_integer, is_number
from .lattice import disc_lattice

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
#: Grid cells per ParticlePool slot: the fitted grid's table (SimParams.max_cells). At the
#: default pool a plume's bounding box needs about a cell a particle; eight leave room for a
#: column blown sideways before the grid must coarsen.
CELLS_PER_PARTICLE = 8
#: The fitted grid's table has at least this many cells (a small pool's plume still spans a
#: box of cells).
MIN_CELLS = 1 << 16
#: Cells the release region may span per axis at the finest grid: cell coordinates are i32
#: on the GPU and float32 resolves positions to 2^-24 of their magnitude.
MAX_SPAN_CELLS = 1 << 20
#: Which faces of the box are walls (SimParams.walls); each name stands for a set of faces.
WALLS = ("box", "open-top", "floor-back", "floor", "none")
#: The faces, by bit of SimParams.wall_mask (the WALLS pipeline constant of
#: wgsl/sim/common.wgsl): -x, +x, floor (-y), ceiling (+y), back (-z), front (+z).
FACES = ("left", "right", "floor", "ceiling", "back", "front")
WALL_FACES = {
    "box": FACES,
    "open-top": ("left", "right", "floor", "back", "front"),
    "floor-back": ("floor", "back"),
    "floor": ("floor",),
    "none": (),
}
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
#: Largest accepted time step, s. Above 0.01 s the report's parameters oscillate and blow apart.
MAX_DT = 0.1
#: Largest emission seed: the GPU's random stream takes it as a u32.
MAX_SEED = (1 << 32) - 1
#: SimParams.resolution's allowed range: h from four times to a quarter of the scene's, the
#: particle count from 1/64 to 64 times.
RESOLUTION_RANGE = (0.25, 4.0)
#: The resolution a scene without one (SimParams.resolution None) runs at on a GPU adapter. A
#: GPU has the throughput a CPU adapter (lavapipe) lacks, so it runs the scene finer: h / 1.9
#: and 1.9^3 = 6.86 times the particles (the default pool of 32768 becomes 224756, its
#: steady smoke of about 15k particles over 100k), for smaller eddies and wisps in the same
#: smoke. A CPU adapter runs the scene as written (1.0), where a step of 50k particles already
#: takes 15-50 ms (README, "Limits"). The default dt of 5 ms stays inside the step limits
#: that shrink with h at 1.9 and up to 3 at least (docs/physics.md, "The resolution knob").
GPU_RESOLUTION = 1.9


def is_cpu_adapter(adapter_type: str | None) -> bool:
    """Whether wgpu's ``adapter_info["adapter_type"]`` is a CPU adapter's ("CPU": lavapipe,
    llvmpipe); the SPH path (pywgsmoke.sim.sph.resolve_path) and the resolution
    (SimParams.resolved) follow it."""
    return adapter_type == "CPU"


def wall_mask(walls: str) -> int:
    """The faces of ``walls`` (a WALLS name) as bits of FACES (bit k: FACES[k] is a wall)."""
    return sum(1 << k for k, face in enumerate(FACES) if face in WALL_FACES[walls])


def release_corner(corner, walls: str, distance: float, side: int) -> Vec3:
    """A corner of the release region, world m: the box's ``corner`` (its lower for side -1,
    its upper for +1) moved ``distance`` m outward on each axis whose face there is no wall."""
    mask = wall_mask(walls)
    return tuple(c if mask >> (2 * axis + (side > 0)) & 1 else c + side * distance
                 for axis, c in enumerate(corner))


# Checks of the annotated types typecheck does not know; each message names the field, the
# value and what it must be.


def _finite_number(name, value):
    if not is_number(value):
        raise ParameterError(f"{name}={value!r}: must be a number")
    if not math.isfinite(value):
        raise ParameterError(f"{name}={value!r}: must be finite")
    return float(value)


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
        radius = _finite_number(f"{name}[{i}].radius", radius)
        if not radius > 0:
            raise ParameterError(f"{name}[{i}].radius={radius!r}: must be > 0")
        out.append((center, radius))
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
        time = _finite_number(f"{name}[{i}].time", time)
        if not 0.0 <= time <= 1e6:
            raise ParameterError(f"{name}[{i}].time={time!r}: allowed range [0, 1e6] s")
        if not (is_integer(count) and 1 <= count <= 1 << 26):
            raise ParameterError(f"{name}[{i}].count={count!r}: must be an integer in "
                                 f"[1, {1 << 26}]")
        out.append((time, int(count)))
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


def _default_spheres():
    # In the plume's way: the rising smoke wraps the lower sphere, off its axis, and meets the
    # upper one where it has spread.
    return (((0.12, 0.85, 0.0), 0.15), ((-0.35, 1.6, 0.2), 0.14))


@dataclass(frozen=True)
class Emitter(Params):
    """One source of smoke (SimParams.emitters; the scene file's ``[[emitters]]``). World
    space, SI units.

    - ``shape``: "disc" (perpendicular to ``velocity``, of ``radius``), "sphere" (a ball of
      ``radius``) or "box" (half-extents ``size``), centred on ``position``.
    - ``velocity`` (m/s) plus ``outward`` (m/s away from the centre: an explosion's burst),
      ``lobes`` (0..0.95): the outward speed and the temperature times ``1 + lobes L(d)`` (at
      least 0.1), ``L`` a smooth random field on the directions ``d`` from the centre
      (emitter.LOBE_COUNT bumps of alternating sign around directions hashed from the seed and
      the emitter; emit.wgsl): a burst that bulges into hot fast lobes and lags in cool
      ones instead of a ball,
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

    SECTION = "emitters"
    CHECKS = {Vec3: _vec3, Bursts: _bursts, Path: _path}

    shape: str = param("disc", doc='"disc", "sphere" or "box"', unit="choice",
                       choices=EMITTER_SHAPES)
    position: Vec3 = param((0.0, 0.1, 0.0), doc="centre, world space", unit="m")
    radius: float = param(0.2, doc="disc or sphere radius", unit="m", low=0.0, low_open=True)
    size: Vec3 = param((0.2, 0.2, 0.2), doc="box half-extents", unit="m", low=0.0,
                       low_open=True)
    velocity: Vec3 = param((0.0, 0.8, 0.0), doc="velocity of the emitted smoke (a disc faces "
                           "along it)", unit="m/s")
    outward: float = param(0.0, doc="speed away from the centre (a burst's: an explosion)",
                           unit="m/s", low=-100.0, high=100.0)
    spread: float = param(8.0, doc="half-angle of the cone of velocities", unit="degrees",
                          low=0.0, high=180.0)
    lobes: float = param(0.0, doc="how much the outward speed and the temperature vary with "
                         "the direction from the centre, in a few random lobes (0: none; an "
                         "explosion's burst: 0.5)", unit="dimensionless", low=0.0, high=0.95)
    rate: float = param(0.0, doc="continuous emission (0: none)", unit="particles/s", low=0.0,
                        high=1e7)
    bursts: Bursts = param((), doc="[[time, count], ...]: particles emitted at once",
                           unit="s, count")
    temperature: float = param(0.0, doc="above the ambient air (negative: cool, heavy air)",
                               unit="K", low=-200.0, high=5000.0)
    material: str = param("smoke", doc='"smoke", "steam", "soot" or "fire"', unit="choice",
                          choices=MATERIALS)
    lifetime: float = param(16.0, doc="mean lifetime of a particle", unit="s", low=0.0,
                            low_open=True)
    lifetime_jitter: float = param(3.0, doc="lifetimes are uniform in lifetime +- this",
                                   unit="s", low=0.0)
    path: Path = param((), doc="[[time, x, y, z], ...]: keyframes of a moving source",
                       unit="s, m")
    orbit_radius: float = param(0.0, doc="a circle around position, horizontal (0: none)",
                                unit="m", low=0.0, high=1e3)
    orbit_period: float = param(4.0, doc="one turn of the orbit", unit="s", low=0.0,
                                low_open=True)

    def _check(self):
        if not self.lifetime_jitter < self.lifetime:
            raise self._bad("lifetime_jitter", f"must be below lifetime={self.lifetime!r}")
        if self.path and self.orbit_radius > 0:
            raise self._bad("path", "an emitter moves along a path or an orbit (orbit_radius "
                            "> 0), not both")
        if self.shape == "disc" and math.hypot(*self.velocity) == 0:
            raise self._bad("velocity", "a disc faces along its velocity, which must be "
                            "non-zero")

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


def _emitters(name, value) -> tuple:
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(f"{name}={value!r}: must be a sequence of Emitter") from None
    for i, e in enumerate(items):
        if not isinstance(e, Emitter):
            raise ParameterError(f"{name}[{i}]={e!r}: must be an Emitter")
    return items


#: The report's model and scene (SimParams.report_model): every field a default may differ
#: in, at the report's value.
REPORT_MODEL = dict(
    rest_density=0.59, particle_mass=5e-5, smoothing_radius=0.06, stiffness=4.0,
    viscosity=0.01, buoyancy=5.0, gravity=(0.0, -9.81, 0.0), dt=0.005,
    domain_min=(-0.6, 0.0, -0.6), domain_max=(0.6, 1.5, 0.6), walls="box", restitution=0.3,
    clamp_pressure=True, air_drag=0.0, wind=(0.0, 0.0, 0.0),
    spheres=(((-0.05, 0.5, 0.03), 0.12), ((0.12, 0.95, -0.06), 0.1)),
    emitter_position=(0.0, 0.08, 0.0), emitter_radius=0.1, emit_rate=240.0,
    emit_velocity=(0.0, 0.5, 0.0), emit_jitter=0.1, lifetime=40.0, lifetime_jitter=5.0,
    emit_spacing=None, resolution=1.0,
    smoke_release=0.0, emit_temperature=0.0, cooling=0.0, heat_mixing=0.0,
    inversion_lapse=0.0, wind_velocity=(0.0, 0.0, 0.0), gust=0.0,
    turbulence=0.0, emit_pattern="lattice", emit_spread=0.0, dissipation=0.0,
)


@dataclass(frozen=True)
class SimParams(Params):
    """Simulation parameters. Construct with keywords; every field has a default.

    Invalid values raise ParameterError (a ValueError) naming the field, its value and the
    allowed range or type, before anything reaches the GPU. Every field's type is checked from
    its annotation (booleans must be bools, integers ints, strings strings), its range from
    its :func:`~pywgsmoke.spec.param` declaration.
    """

    SECTION = "simulation"
    CHECKS = {Vec3: _vec3, Spheres: _spheres, Emitters: _emitters, Path: _path}

    max_particles: int = param(32768, doc="particle pool capacity (times resolution^3)",
                               unit="count", low=1, high=1 << 26, change="rebuild")
    resolution: float | None = param(None, doc="r: h / r, particle_mass / r^3, the pool and "
                                     "the emission rates x r^3, the same smoke in finer "
                                     "particles (default: 1 on a CPU adapter, 1.9 on a GPU; "
                                     "docs/physics.md)", unit="dimensionless",
                                     low=RESOLUTION_RANGE[0], high=RESOLUTION_RANGE[1],
                                     change="rebuild")
    rest_density: float = param(0.59, doc="rho0, the density at rest", unit="kg/m^3", low=0.0,
                                low_open=True)
    particle_mass: float = param(5e-5, doc="mass of one particle", unit="kg", low=0.0,
                                 low_open=True)
    smoothing_radius: float = param(0.06, doc="h, the kernels' support radius and the grid's "
                                    "cell size", unit="m", low=0.0, low_open=True, change="rebuild")
    stiffness: float = param(4.0, doc="k of the pressure p = k (rho - rho0) (eq. 6)", unit="J",
                             low=0.0, low_open=True, panel=(0.1, 20.0))
    viscosity: float = param(0.002, doc="mu of eq. 8 (the report's model: 0.01)", unit="Pa s",
                             low=0.0, panel=(0.0, 0.2))
    buoyancy: float = param(0.0, doc="b of the buoyancy f = b (rho - rho0) g (eq. 9); the "
                            "report's model has 5, the default lifts by heat (docs/physics.md)",
                            unit="dimensionless", panel=(-20.0, 20.0))
    gravity: Vec3 = param((0.0, -9.81, 0.0), doc="g; only enters through the buoyancy terms",
                          unit="m/s^2")
    dt: float = param(0.005, doc="largest time step (above 0.01 s the report's parameters "
                      "oscillate and blow apart)", unit="s", low=0.0, low_open=True,
                      high=MAX_DT)
    domain_min: Vec3 = param((-4.0, 0.0, -2.0), doc="lower corner of the scene's box: its "
                             "walls stand on its faces, the renderer lights and shadows it, "
                             "world space", unit="m", change="rebuild")
    domain_max: Vec3 = param((4.0, 5.0, 3.0), doc="upper corner, world space", unit="m",
                             change="rebuild")
    walls: str = param("floor-back", doc='the faces of the box that are walls: "box" (all '
                       'six, the report\'s), "open-top", "floor-back" (a floor and the wall '
                       'behind), "floor" or "none"; smoke leaves through the others',
                       unit="choice", choices=WALLS, change="pipeline")
    release_distance: float = param(3.0, doc="smoke farther than this outside the box (through "
                                    "a face that is no wall) is released", unit="m", low=0.0,
                                    high=1e4, change="rebuild")
    smoke_release: float = param(1.0 / 256.0, doc="a particle whose smoke has thinned below "
                                 "this amount is released (invisible; 0: never)",
                                 unit="dimensionless", low=0.0, high=1.0)
    restitution: float = param(0.3, doc="normal velocity kept (reversed) on a bounce off a "
                               "wall or a sphere", unit="dimensionless", low=0.0, high=1.0,
                               panel=(0.0, 1.0))
    clamp_pressure: bool = param(True, doc="p = max(k (rho - rho0), 0): no attraction between "
                                 "sparse particles (false: eq. 6 as written)", unit="switch",
                                 change="pipeline")
    air_drag: float = param(2.0, doc="drag toward the air's velocity, a = air_drag (v_air - v) "
                            "(0: none, the report's model)", unit="1/s", low=0.0, high=1000.0,
                            panel=(0.0, 20.0))
    wind: Vec3 = param((0.0, 0.0, 0.0), doc="force density on the smoke", unit="N/m^3",
                       key="wind.force", panel=(-2.0, 2.0))
    # Beyond the report's model: the default of each field below is the report's
    # (report_model()).
    emit_temperature: float = param(60.0, doc="of the emitted smoke, above the ambient air "
                                    "(hot smoke rises by Boussinesq buoyancy)", unit="K",
                                    low=-200.0, high=5000.0, key="emitter.temperature",
                                    panel=(-50.0, 300.0))
    cooling: float = param(0.07, doc="rate the smoke's heat decays toward the ambient air "
                           "where it is, T' - T_a ~ exp(-cooling t)", unit="1/s", low=0.0,
                           high=1000.0, panel=(0.0, 5.0))
    heat_mixing: float = param(0.01, doc="alpha, the eddy diffusivity that mixes heat between "
                               "neighbours, dT'_i/dt = alpha sum_j m (T'_j - T'_i) / rho_j "
                               "lap W_visc(r_ij) (0: each particle keeps its own heat; "
                               "docs/physics.md)", unit="m^2/s", low=0.0, high=10.0,
                               change="pipeline", panel=(0.0, 0.04))
    entrainment: float = param(0.0, doc="how much the heat mixing mixes with the ambient air "
                               "filling the part of a particle's kernel the smoke leaves "
                               "empty (1: as if that air were particles; 0: smoke mixes only "
                               "with smoke and keeps its heat)", unit="dimensionless",
                               low=0.0, high=10.0, panel=(0.0, 2.0))
    thermal_expansion: float = param(1.0 / 300.0, doc="beta of the Boussinesq buoyancy "
                                     "a = -g beta (T' - T_a) (air: about 1 / T_ambient)",
                                     unit="1/K", low=0.0, high=1.0)
    inversion_height: float = param(1.5, doc="where the ambient air's stratification starts, "
                                    "world y (no effect while inversion_lapse is 0)", unit="m",
                                    panel=(0.0, 3.0))
    inversion_lapse: float = param(0.0, doc="the ambient air's warming with height above "
                                   "inversion_height, T_a = lapse (y - height) (> 0: stable, "
                                   "smoke levels out where T' = T_a; 0: uniform air)",
                                   unit="K/m", low=-1000.0, high=1000.0, panel=(0.0, 100.0))
    wind_velocity: Vec3 = param((0.0, 0.0, 0.0), doc="the air's velocity that air_drag pulls "
                                "the smoke toward", unit="m/s", key="wind.velocity")
    gust: float = param(0.15, doc="amplitude of horizontal gusts added to the wind, smooth in "
                        "time, the same for a seed", unit="m/s", low=0.0, high=100.0,
                        key="wind.gust", panel=(0.0, 2.0))
    gust_period: float = param(5.0, doc="typical time between gusts", unit="s", low=0.0,
                               low_open=True, key="wind.gust_period")
    turbulence: float = param(0.65, doc="speed of the curl-noise turbulence added to the air "
                              "(0: none)", unit="m/s", low=0.0, high=100.0,
                              key="turbulence.amplitude", change="pipeline", panel=(0.0, 2.0))
    turbulence_scale: float = param(0.5, doc="size of the eddies", unit="m", low=1e-3,
                                    high=1e3, key="turbulence.scale")
    turbulence_period: float = param(2.0, doc="time for the turbulence to change into a new "
                                     "field", unit="s", low=0.0, low_open=True,
                                     key="turbulence.period")
    emit_pattern: str = param("stream", doc='"stream" (continuous: each particle at a random '
                              'point and moment) or "lattice" (the report\'s layers)',
                              unit="choice", choices=EMIT_PATTERNS, key="emitter.pattern",
                              change="pipeline")
    emit_spread: float = param(8.0, doc="half-angle of the cone of emitted velocities "
                               "(stream)", unit="degrees", low=0.0, high=90.0,
                               key="emitter.spread")
    dissipation: float = param(0.2, doc="rate the visible smoke thins: its amount is "
                               "exp(-dissipation age)", unit="1/s", low=0.0, high=1000.0,
                               panel=(0.0, 2.0))
    spheres: Spheres = param(default_factory=_default_spheres, doc="obstacles, ((x, y, z), "
                             "radius) each, world space (at most MAX_SPHERES); "
                             "Simulation.move_sphere moves them", unit="m", key=None,
                             change="pipeline")
    sphere_paths: tuple[Path, ...] = param((), doc="keyframes (time s, x, y, z m) each "
                                           "sphere's centre moves along, index by index with "
                                           "spheres (empty: it stays)", unit="s, m", key=None)
    emitters: Emitters = param((), doc="several sources (at most MAX_EMITTERS) in place of "
                               "the single emitter of the emitter_* and emit_* fields",
                               unit="Emitter", key=None, change="pipeline")
    emitter_position: Vec3 = param((0.0, 0.1, 0.0), doc="disc centre, world space", unit="m",
                                   key="emitter.position")
    emitter_radius: float = param(0.2, doc="disc radius; the disc is perpendicular to "
                                  "emit_velocity", unit="m", low=0.0, low_open=True,
                                  key="emitter.radius")
    emit_rate: float = param(1300.0, doc="emission rate (0: off; rest spacing: "
                             "SimParams.rest_emit_rate())", unit="particles/s", low=0.0,
                             high=1e7, key="emitter.rate", panel=(0.0, 2000.0))
    emit_velocity: Vec3 = param((0.0, 0.8, 0.0), doc="initial velocity (non-zero while "
                                "emitting); the disc faces along it", unit="m/s",
                                key="emitter.velocity")
    emit_jitter: float = param(0.1, doc="position jitter, a fraction of the lattice spacing",
                               unit="dimensionless", low=0.0, high=1.0, key="emitter.jitter")
    lifetime: float = param(16.0, doc="mean lifetime of a particle", unit="s", low=0.0,
                            low_open=True, key="emitter.lifetime")
    lifetime_jitter: float = param(3.0, doc="lifetimes are uniform in lifetime +- this",
                                   unit="s", low=0.0, key="emitter.lifetime_jitter")
    emit_spacing: float | None = param(None, doc="lattice spacing (default: the rest spacing "
                                       "(m / rho0)^(1/3))", unit="m", low=0.0, low_open=True,
                                       key="emitter.spacing")
    seed: int = param(0, doc="random seed of the emission, an integer >= 0 (same seed, same "
                      "particles)", unit="count", low=0, high=MAX_SEED)
    cells_per_h: int = param(1, doc="grid cells per smoothing radius along an axis "
                             "(docs/benchmarks.md)", unit="count", low=1, high=3,
                             change="rebuild")
    neighbour_list: bool = param(True, doc="the density pass lists neighbours for the force "
                                 "pass (the same sums either way; docs/benchmarks.md)",
                                 unit="switch",
                                 change="rebuild")
    grid_sort: str = param("counting", doc='"counting" or "bitonic" (the report\'s), the '
                           "grid build (the same result; docs/benchmarks.md)", unit="choice",
                           choices=GRID_SORTS, change="rebuild")
    sph_path: str = param("auto", doc='"auto" (lanes on a CPU adapter, else plain), "plain" '
                          'or "lanes"; the same sums either way', unit="choice",
                          choices=SPH_PATHS, change="rebuild")
    wide_cell: int = param(10, doc="lane path: particles a cell takes to be searched in wide "
                           "groups (only the speed changes)", unit="count", low=8,
                           high=(1 << 31) - 1, change="pipeline")

    def _check(self) -> None:
        bad = self._bad
        if not self.lifetime_jitter < self.lifetime:
            raise bad("lifetime_jitter", f"must be below lifetime={self.lifetime!r}")
        for axis in range(3):
            lo, hi = self.domain_min[axis], self.domain_max[axis]
            if not lo < hi:
                raise bad("domain_min", f"min must be < max on every axis ({'xyz'[axis]}: "
                          f"{lo} >= domain_max's {hi})")
        span = max(b - a for a, b in zip(self.release_min, self.release_max))
        if span / self.cell_size > MAX_SPAN_CELLS:
            raise bad("smoothing_radius", f"the release region is {span:g} m across, "
                      f"{span / self.cell_size:.4g} cells: at most {MAX_SPAN_CELLS} allowed "
                      "(enlarge smoothing_radius, shrink the box or release_distance)")
        if len(self.spheres) > MAX_SPHERES:
            raise bad("spheres", f"{len(self.spheres)} given, at most {MAX_SPHERES}")
        for i, (center, radius) in enumerate(self.spheres):
            # The farthest corner of the box inside the sphere: every particle would be pushed
            # to the sphere's surface, outside the box, and none could ever move.
            far = math.sqrt(sum(max(abs(lo - c), abs(hi - c)) ** 2
                                for c, lo, hi in zip(center, self.domain_min, self.domain_max)))
            if far <= radius:
                raise bad("spheres", f"spheres[{i}] (center {center}, radius {radius}) covers "
                          f"the whole domain {self.domain_min}..{self.domain_max}: no particle "
                          "could stay in it")
        if len(self.sphere_paths) > len(self.spheres):
            raise bad("sphere_paths", f"{len(self.sphere_paths)} paths for "
                      f"{len(self.spheres)} spheres")
        if len(self.emitters) > MAX_EMITTERS:
            raise bad("emitters", f"{len(self.emitters)} given, at most {MAX_EMITTERS}")
        for i, e in enumerate(self.emitters):
            if not all(lo <= c < hi for c, lo, hi in zip(e.position, self.domain_min,
                                                         self.domain_max)):
                raise bad("emitters", f"emitters[{i}].position={e.position} must lie inside "
                          f"the domain {self.domain_min}..{self.domain_max}")
        if self.emit_rate > 0 and not self.emitters:
            if math.hypot(*self.emit_velocity) == 0:
                raise bad("emit_velocity", "must be non-zero while emit_rate > 0 (emitted "
                          "layers would stack on each other)")
            if not all(lo <= c < hi for c, lo, hi in zip(self.emitter_position,
                                                         self.domain_min, self.domain_max)):
                raise bad("emitter_position", f"must lie inside the domain "
                          f"{self.domain_min}..{self.domain_max}")
        if self.resolution is not None and self.resolution != 1.0:
            # The resolved parameters are checked as any: a resolution that would take the
            # pool, a rate or h out of its range is refused here, naming the resolution.
            self.resolved(None)

    @classmethod
    def report_model(cls, **overrides) -> SimParams:
        """The report's model and scene, with every extension beyond it off: SPH by its
        equations 2-11 with Kelager's "steam" parameters, the closed box with two spheres, the
        lattice emitter, no heat, air, turbulence or dissipation. ``overrides`` change single
        fields (validated as usual)."""
        return cls(**{**REPORT_MODEL, **overrides})

    def resolution_for(self, adapter_type: str | None) -> float:
        """The resolution r these parameters run at on an adapter of ``adapter_type`` (wgpu's
        ``adapter_info["adapter_type"]``): ``resolution``, or without one 1.0 on a CPU adapter
        and GPU_RESOLUTION on any other."""
        if self.resolution is not None:
            return self.resolution
        return 1.0 if is_cpu_adapter(adapter_type) else GPU_RESOLUTION

    def resolved(self, adapter_type: str | None) -> SimParams:
        """These parameters at their resolution r on an adapter of ``adapter_type`` (see
        :meth:`resolution_for`), with ``resolution=1.0``: resolving again changes nothing.

        The same smoke in r times finer particles. Lengths tied to the particle shrink by r,
        counts of particles grow by r^3:

        - ``smoothing_radius``: h / r; ``emit_spacing`` (where set): / r.
        - ``particle_mass``: m / r^3, so the number density rho0 / m grows by r^3 while the
          rest density rho0 stays: each particle's neighbours within h stay as many, and the
          sums of eq. 2 stay at the scale of rho0 (m W ~ m / h^3).
        - ``max_particles``: ceil(max_particles r^3); ``emit_rate`` and every emitter's
          ``rate``: x r^3; every burst's count: round(count r^3), at least 1. The emitted smoke
          is as dense as before, in r^3 times the particles.

        Kept as they are, with why:

        - ``rest_density``, ``stiffness`` (p = k (rho - rho0), rho at the same scale),
          ``viscosity`` and ``heat_mixing`` (the SPH Laplacians sum m / rho_j over the
          neighbours against the kernel's 1 / h^5: the same operator at any h), ``buoyancy``
          (a force density of rho - rho0), ``wind`` (N/m^3), ``air_drag``, ``gravity``.
        - ``cells_per_h`` and ``wide_cell``: counts per smoothing radius and per cell, which
          hold as many particles at any r; the grid (``max_cells``) follows the pool.
        - ``dt``: a time, the scene's largest step. The step limits shrink with h (sound
          0.4 h / sqrt(k), viscosity h^2 rho0 / (8 mu)): the defaults' 5 ms stays inside them
          up to r of about 2.3 (docs/physics.md).
        - The scene: the box, ``walls``, ``release_distance``, the spheres and their paths, the
          emitters' places, shapes and sizes, velocities, spreads, temperatures, lifetimes;
          the air's wind, gusts and turbulence (``turbulence_scale`` is the eddies' size, not
          the particles'); cooling, dissipation and ``smoke_release`` (a particle's own
          amount); ``emit_jitter`` (a fraction of the spacing) and ``seed``.

        A resolution that takes a field out of its range raises ParameterError naming the
        resolution (the resolved parameters are validated as any)."""
        r = self.resolution_for(adapter_type)
        if self.resolution == 1.0:
            return self
        if r == 1.0:
            return self.replace(resolution=1.0)
        volume = r**3
        changes = dict(
            resolution=1.0,
            smoothing_radius=self.smoothing_radius / r,
            particle_mass=self.particle_mass / volume,
            max_particles=math.ceil(self.max_particles * volume),
            emit_rate=self.emit_rate * volume,
        )
        if self.emit_spacing is not None:
            changes["emit_spacing"] = self.emit_spacing / r
        emitters = []
        for i, e in enumerate(self.emitters):
            scaled = dict(rate=e.rate * volume,
                          bursts=tuple((t, max(1, round(n * volume))) for t, n in e.bursts))
            try:
                emitters.append(e.replace(**scaled))
            except ParameterError as exc:
                raise self._unresolvable(r, f"emitters[{i}].{exc.field}",
                                         getattr(e, exc.field), scaled[exc.field], exc) from None
        changes["emitters"] = tuple(emitters)
        try:
            return self.replace(**changes)
        except ParameterError as exc:
            if exc.field in changes:
                raise self._unresolvable(r, exc.field, getattr(self, exc.field),
                                         changes[exc.field], exc) from None
            raise self._bad("resolution", f"{self._resolution_words(r)}gives: "
                            f"{exc}") from None

    def _resolution_words(self, r: float) -> str:
        if self.resolution is not None:
            return ""
        return f"the default on a GPU adapter, {r:g}, "

    def _unresolvable(self, r: float, name: str, before, after, exc) -> ParameterError:
        """The error of a resolution that takes field ``name`` from ``before`` to ``after``,
        out of its range (``exc``, the resolved field's error)."""
        why = exc.reason if exc.reason is not None else str(exc)
        return self._bad("resolution", f"{self._resolution_words(r)}makes {name}={after!r} "
                         f"(from {before!r}): {why}")

    @classmethod
    def seed_model(cls, **overrides) -> SimParams:
        """Deprecated name of :meth:`report_model`."""
        warnings.warn("SimParams.seed_model() is now SimParams.report_model()",
                      DeprecationWarning, stacklevel=2)
        return cls.report_model(**overrides)

    # ----------------------------------------------------------------------------------------
    @property
    def cell_size(self) -> float:
        """Grid cell edge, m."""
        return self.smoothing_radius / self.cells_per_h

    @property
    def wall_mask(self) -> int:
        """The walls as bits of FACES (bit k: face FACES[k] is a wall)."""
        return wall_mask(self.walls)

    @property
    def release_min(self) -> Vec3:
        """Lower corner of the release region, world m: the box grown by release_distance
        through each face that is no wall; a particle outside it is released."""
        return release_corner(self.domain_min, self.walls, self.release_distance, -1)

    @property
    def release_max(self) -> Vec3:
        """Upper corner of the release region, world m."""
        return release_corner(self.domain_max, self.walls, self.release_distance, 1)

    @property
    def max_cells(self) -> int:
        """Cells of the fitted grid's table (the StartIndexList holds one more): the grid
        covers the particles' bounds each step and coarsens where they span more."""
        return min(MAX_CELLS, max(MIN_CELLS, CELLS_PER_PARTICLE * self.max_particles))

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
        points = len(disc_lattice(self.emitter_radius, self.lattice_spacing))
        return points * speed / self.lattice_spacing


# --------------------------------------------------------------------------------------------
# Validation helpers: each message names the field, the value and the allowed range.
