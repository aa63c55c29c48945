"""What the gallery's scenes are for, measured at full length (a check, not a test: minutes on
lavapipe). Prints, for the examples:

- explosion: particles alive 0.2 s after the burst (>= 20,000), the cloud's rms radius 1 s
  after it against 0.1 s after (>= 3x), its mean height 4 s after against 1 s after (higher);
- fog: after 10 s, the share of particles below 0.35 m (>= 90 %) and the layer's horizontal
  extent (5th to 95th percentile, >= 1 m);
- every other example: `pywgsmoke bench plume`'s figures after 8 s.

    .venv/bin/python tools/targets.py [explosion fog campfire ...]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def explosion(sim, config) -> list[str]:
    from pywgsmoke.bench.plume import rms_radius

    burst = config.sim.emitters[0].bursts[0][0]
    seen = {}
    for after in (0.1, 0.2, 1.0, 4.0):
        sim.advance(burst + after - sim.time)
        seen[after] = sim.read_particles()
    ratio = rms_radius(seen[1.0].position) / rms_radius(seen[0.1].position)
    rise = seen[4.0].position[:, 1].mean() - seen[1.0].position[:, 1].mean()
    return [f"alive 0.2 s after the burst: {len(seen[0.2])} (target >= 20,000)",
            f"rms radius 0.1 s / 1 s after: {rms_radius(seen[0.1].position):.2f} / "
            f"{rms_radius(seen[1.0].position):.2f} m: {ratio:.2f}x (target >= 3x)",
            f"mean height 1 s / 4 s after: {seen[1.0].position[:, 1].mean():.2f} / "
            f"{seen[4.0].position[:, 1].mean():.2f} m: {rise:+.2f} m (target: higher)"]


def fog(sim, config) -> list[str]:
    sim.advance(10.0)
    s = sim.read_particles()
    low = np.mean(s.position[:, 1] < 0.35)
    xz = s.position[:, [0, 2]]
    extent = np.percentile(xz, 95, axis=0) - np.percentile(xz, 5, axis=0)
    return [f"after 10 s: {len(s)} particles, {100 * low:.1f} % below 0.35 m (target >= 90 %)",
            f"horizontal extent (5th-95th percentile): x {extent[0]:.2f} m, z {extent[1]:.2f} m "
            "(target >= 1 m)"]


def plume(sim, config) -> list[str]:
    from pywgsmoke.bench.plume import figure_text, measure

    sim.advance(8.0)
    m = measure(sim.read_particles(), sim.params)
    return [f"after 8 s: {m['particles']} particles ({m['visible']} visible); speed p95 "
            f"{m['speed_p95']:.2f}, max {m['speed_max']:.2f} m/s; fastest band "
            f"{m['max_band_vertical_speed']:.2f} m/s; smoke top {m['smoke_top']:.2f} m; "
            f"{len(m['stalled_bands'])} stalled bands; centreline exponent "
            f"{figure_text(m['centreline_exponent'], 2)}; half-width growth "
            f"{figure_text(m['half_width_growth'], 3)}"]


CHECKS = {"explosion": explosion, "fog": fog}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="examples (default: all)")
    args = parser.parse_args(argv)
    from pywgsmoke import Simulation, gpu, scenefile

    names = args.names or sorted(p.stem for p in EXAMPLES.glob("*.toml"))
    device = gpu.get_device()
    print(f"adapter: {gpu.describe_adapter(gpu.choose_adapter())}")
    for name in names:
        path = EXAMPLES / f"{name}.toml"
        if not path.is_file():
            print(f"{name}: no such example", file=sys.stderr)
            return 2
        config = scenefile.load(path)
        sim = Simulation(config.sim, device=device)
        t0 = time.perf_counter()
        lines = CHECKS.get(name, plume)(sim, config)
        print(f"{name} ({time.perf_counter() - t0:.0f} s):")
        for line in lines:
            print(f"  {line}")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
