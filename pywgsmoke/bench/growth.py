"""The seed's growth table reproduced: particle count and ms per step as the emitter fills the box.

The seed (SPEC section 1) grew a cloud from 2,500 to 52,000 particles over five minutes at
60 FPS on a GTX 960. Here the default scene's emitter runs, between two checkpoints, at the
rate that gives the seed's count at the next one, with lifetimes longer than the run, so the
counts follow the seed's.
``--time-scale S`` runs S times faster (the emission rate times 1/S), reaching the same counts
at S x the seed's checkpoint times: on a CPU adapter, 0.1 turns five minutes into thirty
seconds of simulated time.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

#: (seconds, particles, FPS) from the seed's table.
SEED_TABLE = (
    (10, 2_500, 60), (30, 8_000, 60), (60, 16_000, 60), (90, 23_000, 60), (120, 30_000, 60),
    (150, 35_000, 60), (180, 36_000, 60), (240, 46_000, 60), (300, 52_000, 60),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--time-scale", type=float, default=0.1, metavar="S",
                        help="run S times the seed's time (0 < S <= 1; default 0.1)")
    parser.add_argument("--dt", type=float, default=0.005, help="time step, s (default 0.005)")
    parser.add_argument("--plot", default=None, metavar="FILE",
                        help="also write a plot (PNG/SVG/PDF; needs matplotlib)")
    parser.add_argument("--json", action="store_true", help="print one JSON object only")


def run(time_scale: float, dt: float, device=None, report=None) -> dict:
    from .. import gpu
    from ..sim import Simulation
    from ..sim.params import SimParams

    device = device or gpu.get_device()
    final = SEED_TABLE[-1]
    params = SimParams(
        max_particles=60_000, emit_rate=SEED_TABLE[0][1] / SEED_TABLE[0][0] / time_scale,
        lifetime=final[0] * time_scale * 2, lifetime_jitter=0.0,
    )
    sim = Simulation(params, device=device)
    rows = []
    previous = (0, 0)
    for seed_time, seed_particles, seed_fps in SEED_TABLE:
        rate = (seed_particles - previous[1]) / (seed_time - previous[0]) / time_scale
        previous = (seed_time, seed_particles)
        sim.set_params(sim.params.replace(emit_rate=max(rate, 0.0)))
        target = seed_time * time_scale
        steps = max(0, math.ceil((target - sim.time) / dt - 1e-9))
        for _ in range(max(0, steps - 5)):
            sim.step(dt)
        # Time the last steps before the checkpoint one at a time.
        samples = []
        for _ in range(min(5, steps)):
            t0 = time.perf_counter()
            sim.step(dt)
            gpu.sync(device)
            samples.append((time.perf_counter() - t0) * 1e3)
        row = {
            "seed_time_s": seed_time,
            "sim_time_s": round(sim.time, 6),
            "particles": sim.alive_count,
            "seed_particles": seed_particles,
            "ms_per_step": statistics.median(samples) if samples else float("nan"),
            "seed_fps": seed_fps,
        }
        rows.append(row)
        if report:
            report(row)
    info = gpu.device_adapter_info(device)
    return {"adapter": info.get("device") or "unknown", "time_scale": time_scale,
            "dt": dt, "rows": rows}


def plot(result: dict, path: str) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError("--plot needs matplotlib: pip install 'pywgsmoke[plot]'") from None
    rows = result["rows"]
    t = [r["seed_time_s"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, [r["particles"] for r in rows], "s-", label="pywgsmoke", markersize=8)
    ax.plot(t, [r["seed_particles"] for r in rows], "o--", label="seed (GTX 960)")
    ax.set_xlabel("seed time, s")
    ax.set_ylabel("particles")
    ax2 = ax.twinx()
    ax2.plot(t, [r["ms_per_step"] for r in rows], "^:", color="tab:red", label="ms per step")
    ax2.set_ylabel("ms per step", color="tab:red")
    ax.legend(loc="upper left")
    ax.set_title(f"growth, {result['adapter']}, time scale {result['time_scale']}")
    fig.tight_layout()
    fig.savefig(path)


def main(args) -> int:
    from pathlib import Path

    if not (math.isfinite(args.time_scale) and 0 < args.time_scale <= 1):
        raise ValueError(f"--time-scale={args.time_scale}: allowed range (0, 1]")
    if not (math.isfinite(args.dt) and 0 < args.dt <= 0.01):
        raise ValueError(f"--dt={args.dt}: allowed range (0, 0.01] s")
    if args.plot and not Path(args.plot).resolve().parent.is_dir():
        raise ValueError(f"--plot={args.plot}: folder does not exist")

    def report(row):
        if not args.json:
            print(f"{row['seed_time_s']:6d} {row['sim_time_s']:9.2f} {row['particles']:10d} "
                  f"{row['seed_particles']:10d} {row['ms_per_step']:10.2f}", flush=True)

    if not args.json:
        print("seed_s     sim_s  particles  seed_part    ms/step")
    result = run(args.time_scale, args.dt, report=report)
    if args.plot:
        plot(result, args.plot)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"adapter: {result['adapter']}, time scale {result['time_scale']}")
    sys.stdout.flush()
    return 0
