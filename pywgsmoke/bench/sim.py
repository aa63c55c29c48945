"""Simulation step benchmark: ms per full step and GPU ms per stage.

N particles uniformly at random in a cube at the report's number density (m / rho0 each) in the
middle of the domain, at rest, emitter off; 10 warm-up steps, then the median over S steps
without timestamp queries (ms per step) and over S steps with them (the stage times).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

import numpy as np

_STAGE_OF = {
    "grid_bounds": "grid_particle_divide",
    "grid_fit": "grid_particle_divide",
    "grid_count_divide": "grid_particle_divide",
    "scan": "sort_grid",
    "grid_scatter": "grid_particle_find_start",
    "grid_order_copy": "grid_particle_find_start",
    "group_dispatch_args": "grid_particle_find_start",
    "grid_dispatch_args": "grid_particle_find_start",
    "simulate_particle_density_wide": "simulate_particle_density",
    "simulate_particle_density_four": "simulate_particle_density",
    "dense_dispatch_args": "simulate_particle",
    "simulate_particle_groups": "simulate_particle",
    "dead_return": "simulate_particle",
    # The plain path's two passes.
    "density": "simulate_particle_density",
    "force_and_integrate": "simulate_particle",
}


def _stage_of(name: str) -> str:
    """Timer pass name -> the report's stage it belongs to."""
    if name.startswith("sort"):
        return "sort_grid"
    if name.startswith("emit"):
        return "emit_particle"
    return _STAGE_OF.get(name, name)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--particles", type=int, default=50_000, metavar="N",
                        help="particles in the cube (default 50000)")
    parser.add_argument("--steps", type=int, default=30, metavar="S",
                        help="timed steps after 10 warm-up steps (default 30)")
    parser.add_argument("--dt", type=float, default=1e-4,
                        help="time step, s (default 1e-4: the cube barely moves)")
    parser.add_argument("--grid-sort", choices=("counting", "bitonic"), default="counting",
                        help="grid build (SimParams.grid_sort; default counting)")
    parser.add_argument("--sph-path", choices=("auto", "plain", "lanes"), default="auto",
                        help="SPH path (SimParams.sph_path; default auto: lanes on a CPU "
                        "adapter, plain elsewhere)")
    parser.add_argument("--extensions", action="store_true",
                        help="the default scene's terms beyond the report's model (drag, gusts, "
                        "turbulence, cooling, dissipation); default: the report's model")
    parser.add_argument("--json", action="store_true", help="print one JSON object only")


#: The fields of the default scene's extensions beyond the report's model that cost work per
#: particle (``--extensions``): the drag toward the air, its gusts and turbulence, the heat's
#: mixing between neighbours (a load and a term a neighbour) and its cooling, the smoke's
#: dissipation.
EXTENSION_FIELDS = ("air_drag", "cooling", "heat_mixing", "entrainment", "gust",
                    "gust_period", "turbulence", "turbulence_scale", "turbulence_period",
                    "dissipation")


def scenario(n: int, seed: int = 0, grid_sort: str = "counting", extensions: bool = False):
    """SimParams and the initial positions of the benchmark cube (world m): the report's model,
    or with ``extensions`` the default scene's terms beyond it."""
    from ..sim.params import SimParams

    base = SimParams.report_model()
    side = (n * base.particle_mass / base.rest_density) ** (1.0 / 3.0)
    half = max(0.75 * side, 0.3)  # room around the cube; it expands slowly
    extra = {}
    if extensions:
        default = SimParams()
        extra = {name: getattr(default, name) for name in EXTENSION_FIELDS}
    params = SimParams.report_model(
        max_particles=n, emit_rate=0.0, spheres=(),
        domain_min=(-half, -half, -half), domain_max=(half, half, half), grid_sort=grid_sort,
        **extra)
    rng = np.random.default_rng(seed)
    pos = ((rng.random((n, 3)) - 0.5) * side).astype(np.float32)
    return params, pos, side


def mean_neighbours(pos: np.ndarray, h: float, side: float, sample: int = 400) -> float:
    """Mean count of particles within h (self included) of interior sample particles."""
    rng = np.random.default_rng(1)
    interior = np.flatnonzero((np.abs(pos) < side / 2 - h).all(axis=1))
    if len(interior) == 0:
        interior = np.arange(len(pos))
    picks = rng.choice(interior, size=min(sample, len(interior)), replace=False)
    counts = []
    for i in picks:
        d2 = ((pos - pos[i]) ** 2).sum(axis=1)
        counts.append(int((d2 < h * h).sum()))
    return float(np.mean(counts))


def cube_simulation(n: int, device, grid_sort: str = "counting", extensions: bool = False,
                    sph_path: str = "auto"):
    """(a Simulation holding the benchmark cube at rest, its positions, the cube's side m)."""
    from ..sim import Simulation

    params, pos, side = scenario(n, grid_sort=grid_sort, extensions=extensions)
    params = params.replace(sph_path=sph_path)
    sim = Simulation(params, device=device)
    sim.set_particles(pos, np.zeros_like(pos), np.full(n, 1e6, np.float32))
    return sim, pos, side


def run(n: int, steps: int, dt: float, device=None, grid_sort: str = "counting",
        extensions: bool = False, sph_path: str = "auto") -> dict:
    from .. import gpu

    if n < 1:
        raise ValueError(f"--particles={n}: must be >= 1")
    if steps < 1:
        raise ValueError(f"--steps={steps}: must be >= 1")
    device = device or gpu.get_device()
    sim, pos, side = cube_simulation(n, device, grid_sort, extensions, sph_path)
    params = sim.params
    for _ in range(10):
        sim.step(dt)
    gpu.sync(device)
    timer = gpu.PassTimer(device, max_passes=512)
    wall, wall_timed, per_stage, per_pass = [], [], {}, {}
    for _ in range(steps):
        # One step as a program runs it (the wall clock to the GPU's end), then one with
        # timestamp queries for the stages: those cost 5-10 % on llvmpipe.
        t0 = time.perf_counter()
        sim.step(dt)
        gpu.sync(device)
        wall.append((time.perf_counter() - t0) * 1e3)
        timer.begin()
        t0 = time.perf_counter()
        sim.step(dt, timer=timer)
        times = timer.read()  # waits for the GPU
        wall_timed.append((time.perf_counter() - t0) * 1e3)
        totals: dict[str, float] = {}
        for name, ms in times.items():
            totals[_stage_of(name)] = totals.get(_stage_of(name), 0.0) + ms
            per_pass.setdefault(name, []).append(ms)
        for name, ms in totals.items():
            per_stage.setdefault(name, []).append(ms)
    info = gpu.device_adapter_info(device)
    return {
        "particles": n,
        "ms_per_step": statistics.median(wall),
        "ms_per_step_timed": statistics.median(wall_timed),
        "stages": {k: statistics.median(v) for k, v in per_stage.items()},
        # Per compute pass name (the levels of a scan summed), ms.
        "passes": {k: statistics.median(v) for k, v in per_pass.items()},
        "neighbours": mean_neighbours(pos, params.smoothing_radius, side),
        "adapter": info.get("device") or info.get("description") or "unknown",
        "gpu_timestamps": timer.gpu,
        "grid_sort": grid_sort,
        "sph_path": sim.sph_path,
        "extensions": extensions,
        "steps": steps,
        "dt": dt,
    }


def main(args) -> int:
    if not (math.isfinite(args.dt) and 0 < args.dt <= 0.1):
        raise ValueError(f"--dt={args.dt}: allowed range (0, 0.1] s")
    result = run(args.particles, args.steps, args.dt, grid_sort=args.grid_sort,
                 extensions=args.extensions, sph_path=args.sph_path)
    if args.json:
        print(json.dumps(result))
        return 0
    model = "with the default scene's extensions" if result["extensions"] else "report's model"
    print(f"adapter: {result['adapter']}; {result['sph_path']} SPH path, {result['grid_sort']} "
          f"grid, {model}")
    print(f"particles: {result['particles']}  neighbours (mean, self included): "
          f"{result['neighbours']:.1f}")
    print(f"ms per step (median of {result['steps']}, wall clock incl. sync): "
          f"{result['ms_per_step']:.2f} ({result['ms_per_step_timed']:.2f} with the "
          "timestamp queries of the stage times)")
    kind = "GPU timestamps" if result["gpu_timestamps"] else "wall clock"
    print(f"stages ({kind}, ms):")
    for name, ms in result["stages"].items():
        print(f"  {name:28s} {ms:8.3f}")
    sys.stdout.flush()
    return 0
