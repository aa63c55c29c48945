"""pywgsmoke's simulation step against NVIDIA Warp's SPH example on the CPU, in one run.

Warp stays out of pywgsmoke's dependencies; install it beside it to compare:

    .venv/bin/pip install warp-lang
    .venv/bin/python tools/warp_compare.py [--particles 50000] [--steps 10] [--json]

Both sides do the same work per step on the same particles: the `bench sim` cube (N particles
uniformly at random at the seed's number density, at rest), our parameters (h = 0.06 m,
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


def warp_ms_per_step(n: int, steps: int, dt: float) -> dict:
    try:
        import warp as wp
        from warp.examples.core import example_sph as ex
    except ImportError:
        raise SystemExit("tools/warp_compare.py needs Warp: pip install warp-lang") from None
    from pywgsmoke import bench_sim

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

    for _ in range(3):  # compile and warm up
        step()
    wp.synchronize_device(device)
    times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        step()
        wp.synchronize_device(device)
        times.append((time.perf_counter() - t0) * 1e3)
    dens = rho.numpy()
    return {"ms_per_step": statistics.median(times), "mean_density": float(dens.mean()),
            "version": wp.__version__}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=50_000)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--dt", type=float, default=1e-4)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)

    from pywgsmoke import bench_sim

    warp = warp_ms_per_step(args.particles, args.steps, args.dt)
    ours = bench_sim.run(args.particles, args.steps, args.dt)
    result = {
        "particles": args.particles,
        "warp_cpu_ms_per_step": warp["ms_per_step"],
        "warp_version": warp["version"],
        "warp_mean_density": warp["mean_density"],
        "pywgsmoke_ms_per_step": ours["ms_per_step"],
        "pywgsmoke_adapter": ours["adapter"],
        "speedup": warp["ms_per_step"] / ours["ms_per_step"],
    }
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"{args.particles} particles, median of {args.steps} steps")
    print(f"Warp {warp['version']} (cpu): {warp['ms_per_step']:8.2f} ms/step "
          f"(mean density {warp['mean_density']:.3f})")
    print(f"pywgsmoke ({ours['adapter']}): {ours['ms_per_step']:8.2f} ms/step")
    verdict = "faster" if result["speedup"] >= 1 else "slower"
    print(f"pywgsmoke is {result['speedup']:.2f}x {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
