"""GPU memory of the simulation, measured from the buffers a Simulation really allocates."""

from __future__ import annotations


def simulation_bytes(n: int, device, params=None) -> dict:
    """Bytes per buffer of a Simulation with ``n`` particles (default scene otherwise), and
    the per-particle and per-cell figures derived from them."""
    from .params import SimParams
    from .simulation import Simulation

    # A pool of n, whatever resolution the adapter would give the scene.
    params = (params or SimParams()).replace(max_particles=n, resolution=1.0)
    sim = Simulation(params, device=device)
    sizes = sim.buffer_sizes()
    cells = params.max_cells + 1
    cell_names = ("cell_counts", "cell_starts")
    per_cell = sum(sizes[k] for k in cell_names) / cells
    fixed_names = ("uniforms", "counters", "spheres", "emit_points", "scan levels", *cell_names)
    # Indirect dispatch arguments ("args", "group_args", "pool_args", ...) do not grow with n.
    fixed = sum(v for k, v in sizes.items()
                if k in fixed_names or k.startswith("sorter") or k.endswith("args"))
    per_particle = (sum(sizes.values()) - fixed) / n
    return {"particles": n, "cells": cells, "buffers": sizes, "total": sum(sizes.values()),
            "per_particle": per_particle, "per_cell": per_cell, "sph_path": sim.sph_path}


def print_report(n: int, device) -> None:
    if n < 1:
        raise ValueError(f"--memory={n}: must be >= 1")
    report = simulation_bytes(n, device)
    print(f"GPU memory for {n} particles (default scene, a table of {report['cells']} grid cells, "
          f"{report['sph_path']} SPH path):")
    for name, size in sorted(report["buffers"].items(), key=lambda kv: -kv[1]):
        print(f"  {name:38s} {size / 2**20:10.3f} MiB")
    print(f"  {'total':38s} {report['total'] / 2**20:10.3f} MiB")
    print(f"bytes per particle: {report['per_particle']:.1f}; per grid cell: "
          f"{report['per_cell']:.1f}")
