"""Plume benchmark: how the default scene's smoke moves, against real plumes.

Runs a scene (the default, or ``--scene FILE``) for ``--seconds`` of simulated time and prints,
from the particles then: speeds (95th percentile, maximum), the mean vertical speed in height
bands, the share of particles within 2 h of the domain's top, the column's rms radius near
the source and at mid-height with the growth rate of its half-width against
Morton-Taylor-Turner's (0.1-0.15 a unit of height for a Gaussian half-width), and the drift
downwind: the same scene once more with ``--wind`` (m/s, default 1 0 0) as the air's
velocity, the plume's mean displacement at mid-height along the wind.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

#: Morton, Taylor & Turner (1956): a buoyant plume's Gaussian half-width grows by 0.1-0.15 a
#: unit of height (top-hat entrainment coefficient ~0.1).
MTT_GROWTH = (0.10, 0.15)
#: Height of the bands the column is measured in, m.
BAND = 0.25


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scene", default=None, metavar="FILE", help="scene file (TOML)")
    parser.add_argument("--seconds", type=float, default=8.0,
                        help="simulated time before measuring, s (default 8)")
    parser.add_argument("--wind", type=float, nargs=3, default=(1.0, 0.0, 0.0),
                        metavar=("X", "Y", "Z"),
                        help="air velocity of the windy run, m/s (default 1 0 0)")
    parser.add_argument("--no-wind-run", action="store_true", help="skip the windy run")
    parser.add_argument("--json", action="store_true", help="print one JSON object only")


def _column_radius(xz: np.ndarray) -> float:
    """rms distance from the column's axis (its mean) in the horizontal plane, m."""
    if len(xz) < 2:
        return float("nan")
    return float(np.sqrt(((xz - xz.mean(axis=0)) ** 2).sum(axis=1).mean()))


def rms_radius(position: np.ndarray) -> float:
    """rms distance of points (N x 3, m) from their centroid, m."""
    p = np.asarray(position, np.float64)
    return float(np.sqrt(((p - p.mean(axis=0)) ** 2).sum(axis=1).mean()))


def figure_text(value: float, digits: int = 3) -> str:
    """A figure, or "n/a" where too few particles were there to measure it."""
    return f"{value:.{digits}f}" if math.isfinite(value) else "n/a"


def measure(state, params) -> dict:
    """The plume's figures from a ParticleState of a Simulation with ``params``."""
    pos, vel = state.position.astype(np.float64), state.velocity.astype(np.float64)
    n = len(pos)
    if n == 0:
        raise ValueError("no particles to measure: the scene emitted none")
    speed = np.linalg.norm(vel, axis=1)
    y = pos[:, 1]
    bottom, top = params.domain_min[1], params.domain_max[1]
    # The lowest source: a scene's smoke column starts at its lowest emitter.
    source = min(e.position[1] for e in params.emitter_list)
    mid = 0.5 * (source + top)
    bands = []
    for lo in np.arange(bottom, top, BAND):
        inside = (y >= lo) & (y < lo + BAND)
        if inside.sum() >= 20:
            bands.append({"from": float(lo), "to": float(lo + BAND), "particles": int(inside.sum()),
                          "mean_vertical_speed": float(vel[inside, 1].mean()),
                          "rms_radius": _column_radius(pos[inside][:, [0, 2]])})
    near = (y >= source) & (y < source + BAND)
    middle = np.abs(y - mid) < 0.5 * BAND
    r_near = _column_radius(pos[near][:, [0, 2]])
    r_mid = _column_radius(pos[middle][:, [0, 2]])
    # For a Gaussian exp(-r^2 / b^2) in the plane, the rms radius is the half-width b.
    growth = (r_mid - r_near) / (mid - source - 0.5 * BAND)
    return {
        "particles": n,
        "speed_p95": float(np.percentile(speed, 95)),
        "speed_max": float(speed.max()),
        "bands": bands,
        "max_band_vertical_speed": max(b["mean_vertical_speed"] for b in bands),
        "near_top_fraction": float(np.mean(y > top - 2 * params.smoothing_radius)),
        "rms_radius_near_source": r_near,
        "rms_radius_mid_height": r_mid,
        "radius_ratio": r_mid / r_near,
        "half_width_growth": growth,
        "mid_height": mid,
        "mid_height_x": float(pos[middle, 0].mean()) if middle.any() else float("nan"),
        "mid_height_z": float(pos[middle, 2].mean()) if middle.any() else float("nan"),
    }


def run_scene(config, seconds: float, device=None):
    """(figures, the Simulation) after ``seconds`` of the scene ``config``."""
    from .. import gpu
    from ..sim import Simulation

    sim = Simulation(config.sim, device=device or gpu.get_device())
    sim.advance(seconds)
    return measure(sim.read_particles(), sim.params), sim


def main(args) -> int:
    from .. import scenefile

    if not (math.isfinite(args.seconds) and 0 < args.seconds <= 600):
        raise ValueError(f"--seconds={args.seconds}: allowed range (0, 600]")
    config = scenefile.load(args.scene) if args.scene else scenefile.default()
    t0 = time.perf_counter()
    still, sim = run_scene(config, args.seconds)
    result = {"scene": config.source, "seconds": args.seconds, "still": still,
              "adapter": sim.device.adapter_info.get("device", "unknown"),
              "sph_path": sim.sph_path, "wall_s": time.perf_counter() - t0}
    if not args.no_wind_run:
        windy_config = scenefile.replace_sim(config, wind_velocity=tuple(args.wind))
        windy, _ = run_scene(windy_config, args.seconds, sim.device)
        axis = np.asarray(args.wind, np.float64)
        axis /= max(np.linalg.norm(axis), 1e-12)
        shift = np.array([windy["mid_height_x"] - still["mid_height_x"], 0.0,
                          windy["mid_height_z"] - still["mid_height_z"]])
        result["windy"] = windy
        result["downwind_shift"] = float(shift @ axis)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"scene: {result['scene']}; adapter: {result['adapter']} ({result['sph_path']} "
          f"SPH path); {args.seconds:g} s simulated in {result['wall_s']:.0f} s")
    print(f"particles: {still['particles']}")
    print(f"speed: 95th percentile {still['speed_p95']:.2f} m/s, maximum "
          f"{still['speed_max']:.2f} m/s")
    print("height band (m)    particles  mean vertical speed (m/s)  rms radius (m)")
    for b in still["bands"]:
        print(f"  {b['from']:4.2f} - {b['to']:4.2f}   {b['particles']:9d}  "
              f"{b['mean_vertical_speed']:25.2f}  {b['rms_radius']:14.3f}")
    print(f"within 2 h of the top: {100 * still['near_top_fraction']:.1f} % of the particles")
    print(f"rms radius: {figure_text(still['rms_radius_near_source'])} m near the source, "
          f"{figure_text(still['rms_radius_mid_height'])} m at mid-height "
          f"({still['mid_height']:.2f} m): {figure_text(still['radius_ratio'], 2)}x")
    print(f"half-width growth: {figure_text(still['half_width_growth'])} m a metre of height "
          f"(Morton-Taylor-Turner: {MTT_GROWTH[0]}-{MTT_GROWTH[1]})")
    if "downwind_shift" in result:
        print(f"with the air at {tuple(args.wind)} m/s: the plume at mid-height "
              f"{figure_text(result['downwind_shift'], 2)} m downwind")
    sys.stdout.flush()
    return 0
