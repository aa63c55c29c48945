"""The report's growth table reproduced: particles over time, and the ms a step and a frame take.

The report grew a cloud from 2,500 to 52,000 particles over five minutes and held 60 FPS (16.7
ms a frame) on a GTX 960 throughout. Here the report's own model and scene run
(``SimParams.report_model()``: the closed box, the lattice emitter), the emitter between two
checkpoints at the rate that gives the report's count at the next one, with lifetimes longer
than the run: the particle counts follow the report's table by construction (whole emitted
layers: within 1 %), so they are not the result. The result is what each count costs: ms per
simulation step (median of the 5 steps before each checkpoint) and ms per frame (that step
plus one rendered image, ``--render-size``), against the report's 16.7 ms budget.

``--time-scale S`` runs S times faster (the emission rate times 1/S), reaching the same counts
at S x the report's checkpoint times: 0.1 turns five minutes into thirty seconds of simulated
time. ``--until T`` stops after the checkpoint at report time T s: the dense smoke of the last
rows costs most, so on a CPU adapter the default stops at 150 s (about two minutes on
lavapipe), elsewhere it runs the whole table (300 s).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

#: (seconds, particles, FPS) from the report's table (a GTX 960).
REPORT_TABLE = (
    (10, 2_500, 60), (30, 8_000, 60), (60, 16_000, 60), (90, 23_000, 60), (120, 30_000, 60),
    (150, 35_000, 60), (180, 36_000, 60), (240, 46_000, 60), (300, 52_000, 60),
)

#: ms a frame may take at 60 FPS.
BUDGET_MS = 1000.0 / 60.0

#: --until's default on a CPU adapter (seed seconds): about two minutes on lavapipe.
CPU_UNTIL = 150

PLOT_FORMATS = (".png", ".svg", ".pdf")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--time-scale", type=float, default=0.1, metavar="S",
                        help="run S times the report's time (0 < S <= 1; default 0.1)")
    parser.add_argument("--until", type=float, default=None, metavar="SECONDS",
                        help="stop after the checkpoint at this report time, s (default: "
                        f"{CPU_UNTIL} on a CPU adapter, else {REPORT_TABLE[-1][0]}: the whole "
                        "table)")
    parser.add_argument("--dt", type=float, default=0.005, help="time step, s (default 0.005)")
    parser.add_argument("--render-size", default="640x360", metavar="WxH",
                        help="image size of the frame timed at each checkpoint (default "
                        "640x360); 0 for steps only")
    parser.add_argument("--plot", default=None, metavar="FILE",
                        help="also write a plot (.png, .svg or .pdf; needs matplotlib); "
                        "an interrupted run plots the rows it finished")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object only (progress stays on stderr)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def default_until(device) -> float:
    """--until's default for this device's adapter, seed seconds."""
    from .. import gpu

    cpu = gpu.device_adapter_info(device).get("adapter_type") == "CPU"
    return float(CPU_UNTIL if cpu else REPORT_TABLE[-1][0])


def rows_until(until: float) -> tuple:
    """The report's rows up to report time ``until`` (at least the first)."""
    rows = tuple(r for r in REPORT_TABLE if r[0] <= until + 1e-9)
    return rows or REPORT_TABLE[:1]


def run(time_scale: float, dt: float, device=None, report=None, until: float | None = None,
        render_size: tuple[int, int] | None = (640, 360), progress=None, stop=None) -> dict:
    """Grow the cloud along the report's table; one row per checkpoint.

    ``report(row)`` is called as each row is done; ``progress(done, total, row_index)`` after
    every step (steps of the current row). ``stop`` (:class:`pywgsmoke.stopping.StopRequests`)
    ends the run after the step in progress once ``stop.requested``; so does a
    KeyboardInterrupt. The result then holds the rows done and ``"interrupted": True``.
    """
    from .. import gpu
    from ..sim import Simulation
    from ..sim.params import SimParams

    device = device or gpu.get_device()
    until = default_until(device) if until is None else until
    table = rows_until(until)
    final = REPORT_TABLE[-1]
    # The report's model: its closed box keeps every particle, so the counts follow the table.
    params = SimParams.report_model(
        max_particles=60_000, emit_rate=REPORT_TABLE[0][1] / REPORT_TABLE[0][0] / time_scale,
        lifetime=final[0] * time_scale * 2, lifetime_jitter=0.0,
    )
    sim = Simulation(params, device=device)
    renderer = camera = None
    if render_size:
        import dataclasses

        from .. import scenefile
        from ..render.renderer import Renderer

        # The default scene's light, materials and camera around the report's box and spheres.
        config = scenefile.replace_sim(dataclasses.replace(scenefile.default(), sim=params))
        renderer = Renderer(device, render_size, config.scene, config.render)
        camera = config.camera
    info = gpu.device_adapter_info(device)
    result = {"adapter": info.get("device") or "unknown", "time_scale": time_scale, "dt": dt,
              "until_s": until, "render_size": list(render_size) if render_size else None,
              "rows": [], "interrupted": False}
    previous = (0, 0)

    def stopped() -> bool:
        return stop is not None and stop.requested

    try:
        for index, (report_time, report_particles, report_fps) in enumerate(table):
            rate = (report_particles - previous[1]) / (report_time - previous[0]) / time_scale
            previous = (report_time, report_particles)
            sim.set_params(sim.params.replace(emit_rate=max(rate, 0.0)))
            target = report_time * time_scale
            steps = max(0, math.ceil((target - sim.time) / dt - 1e-9))
            timed = min(5, steps)
            for done in range(steps - timed):
                if stopped():
                    raise KeyboardInterrupt
                sim.step(dt)
                if progress and done % 10 == 9:
                    # A queue of untimed steps would let the progress run ahead of the GPU.
                    gpu.sync(device)
                    progress(done + 1, steps, index)
            # Time the last steps before the checkpoint one at a time.
            samples = []
            for done in range(steps - timed, steps):
                if stopped():
                    raise KeyboardInterrupt
                gpu.sync(device)
                t0 = time.perf_counter()
                sim.step(dt)
                gpu.sync(device)
                samples.append((time.perf_counter() - t0) * 1e3)
                if progress:
                    progress(done + 1, steps, index)
            ms_step = statistics.median(samples) if samples else float("nan")
            render_ms = _render_ms(renderer, sim, camera) if renderer else None
            row = {
                "report_time_s": report_time,
                "sim_time_s": round(sim.time, 6),
                "particles": sim.alive_count,
                "report_particles": report_particles,
                "ms_per_step": ms_step,
                "render_ms": render_ms,
                "ms_per_frame": ms_step + render_ms if render_ms is not None else None,
                "report_fps": report_fps,
                "report_ms_per_frame": 1000.0 / report_fps,
            }
            result["rows"].append(row)
            if report:
                report(row)
    except KeyboardInterrupt:
        result["interrupted"] = True
    return result


def _render_ms(renderer, sim, camera, frames: int = 3) -> float:
    """Median wall ms of a rendered frame of ``sim`` (GPU wait included; the first of the
    checkpoint is not timed: it redraws the shadow map and waits for the readback)."""
    from .. import gpu

    target = renderer.graph.output.texture
    renderer.render(sim, camera, target=target)
    samples = []
    for _ in range(frames):
        gpu.sync(sim.device)
        t0 = time.perf_counter()
        renderer.render(sim, camera, target=target)
        gpu.sync(sim.device)
        samples.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(samples)


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError("--plot needs matplotlib: pip install 'pywgsmoke[plot]'") from None
    return plt


def plot(result: dict, path: str) -> None:
    """Two panels over the report's time: the particles (the report's table, which the run
    follows by construction) and the ms per step and per frame against the 60 FPS budget.
    Written to a temporary name and renamed, so ``path`` is never half-written."""
    plt = _pyplot()
    rows = result["rows"]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7.5, 7.0),
                                      gridspec_kw={"height_ratios": [1, 1.4]})
    report_t = [r[0] for r in REPORT_TABLE]
    top.plot(report_t, [r[1] for r in REPORT_TABLE], "o--", color="tab:orange",
             label="report's table (GTX 960)")
    if rows:
        t = [r["report_time_s"] for r in rows]
        worst = max(abs(r["particles"] - r["report_particles"]) / r["report_particles"]
                    for r in rows)
        top.plot(t, [r["particles"] for r in rows], "s", color="tab:blue", markersize=4,
                 label=f"pywgsmoke (emits to follow it: within {100 * worst:.1f} %)")
    top.set_ylabel("particles")
    top.legend(loc="upper left", fontsize=8)
    top.grid(alpha=0.3)

    bottom.axhline(BUDGET_MS, color="0.3", linestyle="--", linewidth=1)
    bottom.text(report_t[-1], BUDGET_MS * 0.8, f"{BUDGET_MS:.1f} ms budget (60 FPS)",
                fontsize=8, color="0.3", ha="right", va="top")
    bottom.plot(report_t, [1000.0 / r[2] for r in REPORT_TABLE], "o", color="tab:orange",
                label="report: a whole frame, at 60 FPS throughout")
    if rows:
        bottom.plot(t, [r["ms_per_step"] for r in rows], "s-", color="tab:blue",
                    label="pywgsmoke: one simulation step")
        frames = [(r["report_time_s"], r["ms_per_frame"]) for r in rows
                  if r.get("ms_per_frame") is not None]
        if frames:
            w, h = result["render_size"]
            bottom.plot(*zip(*frames), "^-", color="tab:red",
                        label=f"pywgsmoke: a step and a {w}x{h} frame")
    bottom.set_yscale("log")
    bottom.set_ylabel("ms")
    bottom.set_xlabel("report time, s")
    bottom.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize=8)
    bottom.grid(alpha=0.3, which="both")
    state = ", interrupted" if result.get("interrupted") else ""
    fig.suptitle(f"growth: {result['adapter']}, time scale {result['time_scale']}, "
                 f"dt {result['dt']} s{state}", fontsize=10)
    fig.tight_layout()
    out = Path(path)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        fig.savefig(tmp, format=out.suffix[1:].lower())
        os.replace(tmp, out)
    finally:
        plt.close(fig)
        tmp.unlink(missing_ok=True)


def _parse_render_size(text: str) -> tuple[int, int] | None:
    from ..cli import parse_size

    if text.strip() == "0":
        return None
    return parse_size(text, "--render-size", alternative="0")


class _RowProgress:
    """One line per row on stderr (redrawn in place on a terminal, else every 25 %)."""

    def __init__(self, table, stream=None):
        self.table = table
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()
        self._shown = (-1, -1)

    def __call__(self, done: int, total: int, index: int) -> None:
        quarter = 4 * done // max(total, 1)
        if not self.tty and (index, quarter) == self._shown:
            return
        self._shown = (index, quarter)
        report_time, report_particles, _ = self.table[index]
        text = (f"growth: row {index + 1}/{len(self.table)} (seed {report_time} s, "
                f"{report_particles} particles): step {done}/{total}, "
                f"{time.perf_counter() - self.start:.0f} s")
        if self.tty:
            end = "\n" if done >= total else ""
            self.stream.write(f"\r{text}\033[K{end}")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


def main(args) -> int:
    from .. import gpu
    from ..stopping import StopRequests, exit_code

    if not (math.isfinite(args.time_scale) and 0 < args.time_scale <= 1):
        raise ValueError(f"--time-scale={args.time_scale}: allowed range (0, 1]")
    if not (math.isfinite(args.dt) and 0 < args.dt <= 0.01):
        raise ValueError(f"--dt={args.dt}: allowed range (0, 0.01] s")
    if args.until is not None and not (math.isfinite(args.until)
                                       and REPORT_TABLE[0][0] <= args.until):
        raise ValueError(f"--until={args.until}: must be at least {REPORT_TABLE[0][0]} "
                         "(the report's first checkpoint, s)")
    render_size = _parse_render_size(args.render_size)
    if args.plot:
        path = Path(args.plot)
        if path.suffix.lower() not in PLOT_FORMATS:
            raise ValueError(f"--plot={args.plot}: use a {', '.join(PLOT_FORMATS)} file")
        if not path.resolve().parent.is_dir():
            raise ValueError(f"--plot={args.plot}: folder does not exist")
        _pyplot()  # before the run, not after minutes of it

    device = gpu.get_device()
    until = default_until(device) if args.until is None else args.until
    table = rows_until(until)
    progress = None if args.quiet else _RowProgress(table)

    def report(row):
        if args.json:
            return
        frame = f"{row['ms_per_frame']:10.2f}" if row["ms_per_frame"] is not None else \
            f"{'-':>10s}"
        print(f"{row['report_time_s']:6d} {row['sim_time_s']:9.2f} {row['particles']:10d} "
              f"{row['report_particles']:10d} {row['ms_per_step']:10.2f} {frame}", flush=True)

    if not args.json:
        print(f"growth: report's table to {table[-1][0]} s ({len(table)} of {len(REPORT_TABLE)} "
              f"rows), time scale {args.time_scale}, dt {args.dt} s; "
              f"budget {BUDGET_MS:.1f} ms a frame (the report's 60 FPS)")
        print("report_s     sim_s  particles  report_part    ms/step   ms/frame")
    # A signal sets a flag the step loop reads: a KeyboardInterrupt raised while the main
    # thread waits inside the GPU bindings can be swallowed there, and the run went on.
    with StopRequests(first_message="stopping after the step in progress; the rows done are "
                      "kept") as stop:
        result = run(args.time_scale, args.dt, device=device, report=report, until=until,
                     render_size=render_size, progress=progress, stop=stop)
    if args.plot:
        plot(result, args.plot)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"adapter: {result['adapter']}, time scale {result['time_scale']}"
              + (f"; plot: {args.plot}" if args.plot else ""))
    sys.stdout.flush()
    if result["interrupted"]:
        done = len(result["rows"])
        kept = f"; {args.plot} has them" if args.plot else ""
        print(f"pywgsmoke: interrupted after {done} of {len(table)} rows{kept}",
              file=sys.stderr)
        return exit_code(stop.signum) if stop.requested else 130
    return 0
