"""The simulation step of two source trees in one process, alternated (a benchmark, not a test).

On a machine whose speed drifts (this project's 2-core VM: up to 50 % within a minute), only
numbers taken in the same process, interleaved, compare. This loads the package of another
tree (a git worktree of an older commit, say) beside this one, builds the same scene in both,
checks that both give the same particles to the bit after a few steps, then times single steps
in ABBA rounds (old, new, new, old; then new, old, old, new) with GPU timestamps per pass, and
prints per-pass medians and the median of the per-round ratios new/old.

    git worktree add /tmp/old HEAD~1
    .venv/bin/python tools/ab_compare.py /tmp/old [--particles 50000] [--rounds 16]
    .venv/bin/python tools/ab_compare.py /tmp/old --state saved.npz [--capacity N]
    .venv/bin/python tools/ab_compare.py /tmp/old --sph-path plain

``--state`` takes an .npz with ``position``, ``velocity`` and ``lifetime`` arrays (a state
saved from any run, e.g. the dense smoke of ``bench growth``); without it the scene is the
``bench sim`` cube. Which tree is built first can bias small passes by a few per cent:
``--new-first`` swaps it.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
from importlib import import_module
from pathlib import Path

import numpy as np


def load_tree(name: str, root: Path):
    """Import the package ``pywgsmoke`` found under ``root`` as module ``name``."""
    package = root / "pywgsmoke"
    if not (package / "__init__.py").is_file():
        raise ValueError(f"{root}: no pywgsmoke package there")
    spec = importlib.util.spec_from_file_location(
        name, package / "__init__.py", submodule_search_locations=[str(package)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _module(pkg: str, *names: str):
    """The first of the modules ``names`` that package ``pkg`` has (the layout moved: an older
    tree has pywgsmoke.params and pywgsmoke.bench_sim, a newer one pywgsmoke.sim.params and
    pywgsmoke.bench.sim)."""
    for name in names:
        try:
            return import_module(f"{pkg}.{name}")
        except ModuleNotFoundError:
            continue
    raise ModuleNotFoundError(f"{pkg} has none of {names}")


def build(pkg: str, args, state, extensions: bool = False):
    """A Simulation of package ``pkg`` on the chosen scene (the report's model, or with
    ``extensions`` the default scene's terms beyond it), after a few steps."""
    gpu = import_module(pkg + ".gpu")
    sim_mod = _module(pkg, "sim.simulation", "sim")
    params_mod = _module(pkg, "sim.params", "params")
    device = gpu.get_device()
    # An older tree's defaults are the report's model; a newer one names it.
    report_model = getattr(params_mod.SimParams, "report_model", params_mod.SimParams)
    if state is None:
        bench = _module(pkg, "bench.sim", "bench_sim")
        kw = {"extensions": True} if extensions else {}
        params, pos, _ = bench.scenario(args.particles, **kw)
        vel, life = np.zeros_like(pos), np.full(len(pos), 1e6, np.float32)
    else:
        pos, vel, life = state["position"], state["velocity"], state["lifetime"]
        params = report_model(max_particles=args.capacity or max(len(pos), 1), emit_rate=0.0)
    if args.sph_path != "auto":
        params = params.replace(sph_path=args.sph_path)
    sim = sim_mod.Simulation(params, device=device)
    sim.set_particles(pos, vel, life)
    for _ in range(3):
        sim.step(args.dt)
    return sim, gpu.PassTimer(device, max_passes=256)


def snapshot(sim) -> list[np.ndarray]:
    s = sim.read_particles()
    order = np.argsort(s.index)
    return [s.index[order], s.position[order], s.velocity[order], s.density[order],
            s.pressure[order], s.force[order]]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, nargs="?", default=None,
                        help="the other tree (its root folder); not with --extensions")
    parser.add_argument("--extensions", action="store_true",
                        help="compare this tree's report model (old) with the same cube under "
                        "the default scene's extensions (new): the extensions' cost")
    parser.add_argument("--particles", type=int, default=50_000,
                        help="particles of the bench sim cube (default 50000)")
    parser.add_argument("--state", type=Path, default=None, help="an .npz state instead")
    parser.add_argument("--capacity", type=int, default=0,
                        help="max_particles with --state (default: the state's count)")
    parser.add_argument("--rounds", type=int, default=16, help="ABBA rounds (default 16)")
    parser.add_argument("--dt", type=float, default=1e-4, help="time step, s (default 1e-4)")
    parser.add_argument("--new-first", action="store_true", help="build the new tree first")
    parser.add_argument("--sph-path", choices=("auto", "plain", "lanes"), default="auto",
                        help="SPH path of both (SimParams.sph_path; default auto: lanes on a "
                        "CPU adapter)")
    args = parser.parse_args(argv)
    if args.particles < 1 or args.rounds < 1 or args.capacity < 0:
        parser.error("--particles and --rounds must be >= 1, --capacity >= 0")
    if not 0 < args.dt <= 0.01:
        parser.error(f"--dt={args.dt}: allowed range (0, 0.01] s")
    if args.extensions == (args.old is not None):
        parser.error("give either the other tree or --extensions")
    if args.old is not None and not (args.old / "pywgsmoke" / "__init__.py").is_file():
        parser.error(f"{args.old}: no pywgsmoke package there")
    if args.extensions and args.state is not None:
        parser.error("--extensions times the bench sim cube; not with --state")
    state = None
    if args.state is not None:
        if not args.state.is_file():
            parser.error(f"--state={args.state}: no such file")
        state = np.load(args.state)
        if args.capacity and args.capacity < len(state["position"]):
            parser.error(f"--capacity={args.capacity}: below the state's "
                         f"{len(state['position'])} particles")
    here = Path(__file__).resolve().parents[1]
    load_tree("pywgsmoke_new", here)
    if args.extensions:
        trees = [("old", "pywgsmoke_new", False), ("new", "pywgsmoke_new", True)]
    else:
        load_tree("pywgsmoke_old", args.old.resolve())
        trees = [("old", "pywgsmoke_old", False), ("new", "pywgsmoke_new", False)]
    if args.new_first:
        trees.reverse()
    sims = {tag: build(pkg, args, state, ext) for tag, pkg, ext in trees}
    same = [True]
    if not args.extensions:
        same = [np.array_equal(a, b) for a, b in
                zip(snapshot(sims["old"][0]), snapshot(sims["new"][0]))]
        fields = ("index", "position", "velocity", "density", "pressure", "force")
        print("same to the bit after 3 steps:",
              ", ".join(f"{f} {'yes' if s else 'NO'}" for f, s in zip(fields, same)))
    else:
        print("old: the report's model; new: the default scene's extensions, same cube")

    def timed(tag):
        sim, timer = sims[tag]
        timer.begin()
        sim.step(args.dt, timer=timer)
        times = timer.read()
        times["GPU sum"] = sum(times.values())
        return times

    values: dict[str, dict[str, list[float]]] = {"old": {}, "new": {}}
    ratios: dict[str, list[float]] = {}
    for r in range(args.rounds):
        order = ("old", "new", "new", "old") if r % 2 == 0 else ("new", "old", "old", "new")
        runs = {"old": [], "new": []}
        for tag in order:
            runs[tag].append(timed(tag))
        names = set().union(*(t for rs in runs.values() for t in rs))
        for name in names:
            totals = {}
            for tag, rs in runs.items():
                got = [t.get(name, 0.0) for t in rs]
                values[tag].setdefault(name, []).extend(got)
                totals[tag] = sum(got)
            if totals["old"] > 0 and totals["new"] > 0:
                ratios.setdefault(name, []).append(totals["new"] / totals["old"])
    names = sorted(set(values["old"]) | set(values["new"]), key=lambda n: (n == "GPU sum", n))
    print(f"{'pass (GPU ms, medians)':34s}{'old':>9s}{'new':>9s}{'new/old':>9s}")
    for name in names:
        old = statistics.median(values["old"].get(name, [0.0]))
        new = statistics.median(values["new"].get(name, [0.0]))
        ratio = f"{statistics.median(ratios[name]):9.3f}" if name in ratios else f"{'-':>9s}"
        print(f"{name:34s}{old:9.3f}{new:9.3f}{ratio}")
    return 0 if all(same) else 1


if __name__ == "__main__":
    raise SystemExit(main())
