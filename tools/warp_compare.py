"""pywgsmoke's simulation step against NVIDIA Warp's SPH example on the CPU, in one run.

Warp stays out of pywgsmoke's dependencies; install it beside it to compare:

    .venv/bin/pip install warp-lang
    .venv/bin/python tools/warp_compare.py [--particles 50000] [--rounds 6] [--steps 5] [--json]

Both sides do the same work per step on the same particles: the `bench sim` cube (N particles
uniformly at random at the report's number density, at rest), our parameters (h = 0.06 m,
m = 5e-5 kg, rho0 = 0.59, k = 4, mu = 0.01, ~11 neighbours), a tiny dt: a grid build, the
density pass, the pressure + viscosity force pass and the integration. Warp runs the kernels of
`warp.examples.core.example_sph` (hash grid, density, acceleration, kick, drift, bounds) on its
"cpu" device; pywgsmoke runs on its chosen adapter (lavapipe on a machine without a GPU).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time


def warp_stepper(n: int, dt: float):
    """Warp's SPH example on the bench cube: (one synchronised step, the Warp version, a
    function giving the mean density)."""
    try:
        import warp as wp
        from warp.examples.core import example_sph as ex
    except ImportError:
        raise SystemExit("tools/warp_compare.py needs Warp: pip install warp-lang") from None
    from pywgsmoke.bench import sim as bench_sim

    wp.config.quiet = True
    wp.init()
    params, pos, side = bench_sim.scenario(n)
    h, m = params.smoothing_radius, params.particle_mass
    device = "cpu"
    x = wp.array(pos - pos.min(axis=0), dtype=wp.vec3, device=device)  # Warp's box starts at 0
    v = wp.zeros(n, dtype=wp.vec3, device=device)
    rho = wp.zeros(n, dtype=float, device=device)
    a = wp.zeros(n, dtype=wp.vec3, device=device)
    cells = max(1, int(side / h))
    grid = wp.HashGrid(cells, cells, cells, device=device)
    density_norm = 315.0 * m / (64.0 * math.pi * h**9)
    pressure_norm = -45.0 * m / (math.pi * h**6)
    viscous_norm = 45.0 * params.viscosity * m / (math.pi * h**6)

    def step():
        grid.build(x, h)
        wp.launch(ex.compute_density, dim=n, inputs=[grid.id, x, rho, density_norm, h],
                  device=device)
        wp.launch(ex.get_acceleration, dim=n,
                  inputs=[grid.id, x, v, rho, a, params.stiffness, params.rest_density, 0.0,
                          pressure_norm, viscous_norm, h], device=device)
        wp.launch(ex.kick, dim=n, inputs=[v, a, dt], device=device)
        wp.launch(ex.drift, dim=n, inputs=[x, v, dt], device=device)
        wp.launch(ex.apply_bounds, dim=n, inputs=[x, v, -0.95, side, side, side], device=device)
        wp.synchronize_device(device)

    return step, wp.__version__, lambda: float(rho.numpy().mean())


def ours_stepper(n: int, dt: float):
    """pywgsmoke's simulation on the same cube: (one step to the GPU's end, the adapter)."""
    from pywgsmoke import gpu
    from pywgsmoke.bench import sim as bench_sim

    device = gpu.get_device()
    sim, _, _ = bench_sim.cube_simulation(n, device)

    def step():
        sim.step(dt)
        gpu.sync(device)

    info = gpu.device_adapter_info(device)
    return step, info.get("device") or info.get("description") or "unknown"


def timed(step, count: int) -> float:
    """Median wall-clock ms of ``count`` calls of ``step``."""
    times = []
    for _ in range(count):
        t0 = time.perf_counter()
        step()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=50_000)
    parser.add_argument("--steps", type=int, default=5, help="timed steps a side a round")
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--dt", type=float, default=1e-4)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if args.particles < 1 or args.steps < 1 or args.rounds < 1:
        raise SystemExit("--particles, --steps and --rounds must be >= 1")

    warp_step, warp_version, warp_density = warp_stepper(args.particles, args.dt)
    ours_step, adapter = ours_stepper(args.particles, args.dt)
    for step in (warp_step, ours_step):  # compile and warm up
        for _ in range(5):
            step()
    # Rounds alternate which side goes first, and each round's ratio compares two medians
    # taken seconds apart: this VM's speed drifts within a minute, and llvmpipe's threads
    # feel a busy second core where Warp's single CPU thread does not.
    warp_ms, ours_ms, ratios = [], [], []
    for r in range(args.rounds):
        order = (("warp", warp_step), ("ours", ours_step))
        got = {name: timed(step, args.steps) for name, step in (order if r % 2 == 0
                                                                 else order[::-1])}
        warp_ms.append(got["warp"])
        ours_ms.append(got["ours"])
        ratios.append(got["warp"] / got["ours"])
    result = {
        "particles": args.particles,
        "rounds": args.rounds,
        "steps_per_round": args.steps,
        "warp_cpu_ms_per_step": statistics.median(warp_ms),
        "warp_version": warp_version,
        "warp_mean_density": warp_density(),
        "pywgsmoke_ms_per_step": statistics.median(ours_ms),
        "pywgsmoke_adapter": adapter,
        "speedup": statistics.median(ratios),
        "speedup_per_round": ratios,
    }
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"{args.particles} particles, {args.rounds} rounds of {args.steps} steps a side "
          "(medians)")
    print(f"Warp {warp_version} (cpu): {result['warp_cpu_ms_per_step']:8.2f} ms/step "
          f"(mean density {result['warp_mean_density']:.3f})")
    print(f"pywgsmoke ({adapter}): {result['pywgsmoke_ms_per_step']:8.2f} ms/step")
    verdict = "faster" if result["speedup"] >= 1 else "slower"
    print(f"pywgsmoke is {result['speedup']:.2f}x {verdict} (median of the rounds' ratios; "
          f"rounds {min(ratios):.2f}-{max(ratios):.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
