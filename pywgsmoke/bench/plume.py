"""Plume benchmark: how a scene's smoke moves, against real plumes.

Runs a scene (the default, or ``--scene FILE``) and, at each of ``--seconds`` (simulated time,
default 8 12 20), measures its *visible* particles (smoke amount at least VISIBLE): speeds
(95th percentile, maximum); the mean vertical speed and rms radius in 0.25 m height bands up to
the smoke's top; the stalled bands (above 0.5 m, at least 10 % of the visible particles, rising
slower than 0.15 m/s on average); the share above 3 m; the centreline speed's power law in
height over the column above three source diameters, beside Morton-Taylor-Turner's -1/3 for a
point source; the growth of the column's half-width against their 0.1-0.15. Then the drift
downwind: the same scene once more with ``--wind`` (m/s, default 1 0 0) as the air's velocity,
the plume's mean displacement at mid-height along the wind, at the first time.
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
#: Their point-source plume's centreline speed falls as height^(-1/3).
MTT_EXPONENT = -1.0 / 3.0
#: Height of the bands the column is measured in, m.
BAND = 0.25
#: A particle counts as visible from this smoke amount on (5 % of what it was emitted with).
VISIBLE = 0.05
#: A stalled band: above STALL_ABOVE m, at least STALL_SHARE of the visible particles, rising
#: slower than STALL_SPEED m/s on average. A real plume in still air has none.
STALL_ABOVE, STALL_SHARE, STALL_SPEED = 0.5, 0.10, 0.15
#: The share of the visible smoke above this height (m) says whether the plume keeps rising.
HIGH = 3.0
#: The column's axis: particles within this fraction of a band's rms radius of its centre give
#: its centreline speed.
AXIS_FRACTION = 0.5
#: Bands with fewer visible particles than this are not measured.
MIN_BAND = 20
#: Longest run, s of simulated time.
MAX_SECONDS = 600.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scene", default=None, metavar="FILE", help="scene file (TOML)")
    parser.add_argument("--seconds", type=float, nargs="+", default=[8.0, 12.0, 20.0],
                        metavar="T", help="simulated times to measure at, s (default 8 12 20)")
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


def _fit(x, y) -> float:
    """Slope of the least-squares line through (x, y); nan for fewer than three points."""
    if len(x) < 3:
        return float("nan")
    return float(np.polyfit(np.asarray(x, np.float64), np.asarray(y, np.float64), 1)[0])


def measure(state, params) -> dict:
    """The plume's figures from a ParticleState of a Simulation with ``params`` (world m,
    m/s), over its visible particles (all of them where the state has no smoke amounts)."""
    pos, vel = state.position.astype(np.float64), state.velocity.astype(np.float64)
    smoke = getattr(state, "smoke", None)
    visible = np.ones(len(pos), bool) if smoke is None else np.asarray(smoke) >= VISIBLE
    total = len(pos)
    pos, vel = pos[visible], vel[visible]
    n = len(pos)
    if n == 0:
        raise ValueError("no visible particles to measure: the scene emitted none, or its "
                         "smoke has faded")
    speed = np.linalg.norm(vel, axis=1)
    y = pos[:, 1]
    # The lowest source: a scene's smoke column starts at its lowest emitter.
    emitters = params.emitter_list
    source = min(e.position[1] for e in emitters)
    diameter = 2.0 * max(e.radius for e in emitters)
    top = float(np.percentile(y, 99.5))
    bands = []
    for lo in np.arange(math.floor(y.min() / BAND) * BAND, top, BAND):
        inside = (y >= lo) & (y < lo + BAND)
        count = int(inside.sum())
        if count < MIN_BAND:
            continue
        xz = pos[inside][:, [0, 2]]
        radius = _column_radius(xz)
        off_axis = np.linalg.norm(xz - xz.mean(axis=0), axis=1)
        axis = off_axis <= AXIS_FRACTION * radius
        w = vel[inside, 1]
        bands.append({"from": float(lo), "to": float(lo + BAND), "particles": count,
                      "share": count / n, "mean_vertical_speed": float(w.mean()),
                      "centreline_speed": float(w[axis].mean()) if axis.any() else float("nan"),
                      "rms_radius": radius})
    stalled = [b for b in bands if b["from"] >= STALL_ABOVE and b["share"] >= STALL_SHARE
               and b["mean_vertical_speed"] < STALL_SPEED]
    # The column above three source diameters (MTT's far field), where it still rises: the
    # centreline speed's power law in the height above the source, and the half-width's growth.
    column = [b for b in bands if b["from"] >= source + 3.0 * diameter
              and b["centreline_speed"] > 0.0]
    heights = [0.5 * (b["from"] + b["to"]) - source for b in column]
    exponent = _fit(np.log(heights), np.log([b["centreline_speed"] for b in column])) \
        if column else float("nan")
    rising = [b for b in bands if b["from"] >= source and b["mean_vertical_speed"] > 0.0]
    growth = _fit([0.5 * (b["from"] + b["to"]) for b in rising],
                  [b["rms_radius"] for b in rising])
    mid = 0.5 * (source + top)
    middle = np.abs(y - mid) < 0.5 * BAND
    return {
        "particles": total,
        "visible": n,
        "speed_p95": float(np.percentile(speed, 95)),
        "speed_max": float(speed.max()),
        "bands": bands,
        "max_band_vertical_speed": max(b["mean_vertical_speed"] for b in bands),
        "stalled_bands": stalled,
        "smoke_top": top,
        "share_above_high": float(np.mean(y > HIGH)),
        "centreline_exponent": exponent,
        "column_bands": len(column),
        # For a Gaussian exp(-r^2 / b^2) in the plane, the rms radius is the half-width b.
        "half_width_growth": growth,
        "mid_height": mid,
        "mid_height_x": float(pos[middle, 0].mean()) if middle.any() else float("nan"),
        "mid_height_z": float(pos[middle, 2].mean()) if middle.any() else float("nan"),
    }


def run_scene(config, times, device=None):
    """(figures at each of ``times`` (s, ascending), the Simulation) of the scene ``config``."""
    from .. import gpu
    from ..sim import Simulation

    sim = Simulation(config.sim, device=device or gpu.get_device())
    figures = []
    for t in times:
        sim.advance(t - sim.time)
        figures.append(measure(sim.read_particles(), sim.params))
    return figures, sim


def check_times(times) -> list[float]:
    """``--seconds`` ascending and each within (0, MAX_SECONDS]; ValueError naming a bad one."""
    for t in times:
        if not (math.isfinite(t) and 0 < t <= MAX_SECONDS):
            raise ValueError(f"--seconds={t:g}: allowed range (0, {MAX_SECONDS:g}] s")
    return sorted(set(times))


def _print_figures(t: float, m: dict) -> None:
    print(f"\nat {t:g} s: {m['particles']} particles, {m['visible']} visible "
          f"(smoke >= {VISIBLE:g}); smoke top {m['smoke_top']:.2f} m")
    print(f"  speed: 95th percentile {m['speed_p95']:.2f} m/s, maximum {m['speed_max']:.2f} m/s")
    print("  height band (m)   share  mean vertical (m/s)  centreline (m/s)  rms radius (m)")
    for b in m["bands"]:
        flag = "  stalled" if b in m["stalled_bands"] else ""
        print(f"    {b['from']:4.2f} - {b['to']:4.2f}  {100 * b['share']:5.1f} %"
              f"  {b['mean_vertical_speed']:19.2f}  {figure_text(b['centreline_speed'], 2):>16}"
              f"  {b['rms_radius']:14.3f}{flag}")
    print(f"  stalled bands (above {STALL_ABOVE:g} m, >= {100 * STALL_SHARE:.0f} % of the "
          f"visible, rising < {STALL_SPEED:g} m/s): {len(m['stalled_bands'])}")
    print(f"  above {HIGH:g} m: {100 * m['share_above_high']:.1f} % of the visible particles")
    print(f"  centreline speed ~ height^{figure_text(m['centreline_exponent'], 2)} over "
          f"{m['column_bands']} bands above three source diameters (Morton-Taylor-Turner: "
          f"{MTT_EXPONENT:.2f})")
    print(f"  half-width growth: {figure_text(m['half_width_growth'])} m a metre of height "
          f"(Morton-Taylor-Turner: {MTT_GROWTH[0]}-{MTT_GROWTH[1]})")


def main(args) -> int:
    from .. import scenefile

    times = check_times(args.seconds)
    config = scenefile.load(args.scene) if args.scene else scenefile.default()
    t0 = time.perf_counter()
    still, sim = run_scene(config, times)
    result = {"scene": config.source, "seconds": times,
              "still": dict(zip((f"{t:g}" for t in times), still)),
              "adapter": sim.device.adapter_info.get("device", "unknown"),
              "sph_path": sim.sph_path, "wall_s": time.perf_counter() - t0}
    if not args.no_wind_run:
        windy_config = scenefile.replace_sim(config, wind_velocity=tuple(args.wind))
        (windy,), _ = run_scene(windy_config, times[:1], sim.device)
        axis = np.asarray(args.wind, np.float64)
        axis /= max(np.linalg.norm(axis), 1e-12)
        first = still[0]
        shift = np.array([windy["mid_height_x"] - first["mid_height_x"], 0.0,
                          windy["mid_height_z"] - first["mid_height_z"]])
        result["windy"] = windy
        result["downwind_shift"] = float(shift @ axis)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"scene: {result['scene']}; adapter: {result['adapter']} ({result['sph_path']} "
          f"SPH path); {times[-1]:g} s simulated in {result['wall_s']:.0f} s")
    for t, m in zip(times, still):
        _print_figures(t, m)
    if "downwind_shift" in result:
        print(f"\nwith the air at {tuple(args.wind)} m/s: the plume at mid-height "
              f"{figure_text(result['downwind_shift'], 2)} m downwind at {times[0]:g} s")
    sys.stdout.flush()
    return 0
