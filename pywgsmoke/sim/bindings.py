"""The simulation's bind group: one binding number for each WGSL variable name, defined here.

Every simulation shader (``wgsl/sim/**.wgsl``) declares the buffers it uses at
``@group(0) @binding(N)`` under the variable names below, and a kernel names the variables its
entry point reads (``kernels.py``); the bind group is made from those names.
``tests/sim/test_bindings.py`` reads every ``@binding(N) var`` of the simulation's WGSL and
fails when a number differs from this table or a name is missing from it.

A variable names the buffer it is bound to (``Simulation.buffers``); some buffers are bound
under two names, read-only in one pass and written in another (a buffer used as INDIRECT
arguments must be bound read-only in the pass that dispatches from it).
"""

from __future__ import annotations

from typing import NamedTuple


class Binding(NamedTuple):
    number: int
    buffer: str


#: WGSL variable -> (binding number, Simulation.buffers key)
BINDINGS: dict[str, Binding] = {
    name: Binding(number, buffer)
    for number, (name, buffer) in enumerate((
        ("u", "uniforms"),               # SimUniforms
        ("pool", "pool"),                # ParticlePool
        ("sorted", "sorted"),            # ParticlePoolSorted
        ("dead_list", "dead_list"),      # DeadList
        ("grid_keys", "grid_keys"),      # GridList keys (cell index)
        ("grid_values", "grid_values"),  # GridList values (ParticlePool slot), ordered
        ("starts", "cell_starts"),       # StartIndexList
        ("counters", "counters"),        # Counters
        ("args", "args"),                # DispatchArgs over the grid's particles (read)
        ("spheres", "spheres"),          # sphere obstacles (uniform)
        ("emit_points", "emit_points"),  # the emitter's sample points
        ("args_out", "args"),            # DispatchArgs, written by group_dispatch_args
        ("cell_counts", "cell_counts"),  # counting build: particles per cell
        ("slot_cell", "slot_cell"),      # counting build: (cell, rank) per slot
        ("unordered", "unordered"),      # GridList values before each cell is ordered
        ("released", "released"),        # a bit per slot released this step
        ("pool_args", "pool_args"),      # DispatchArgs over the slots in use
        # The lane path's density groups and neighbour list (wgsl/sim/sph/lanes).
        ("neighbours", "neighbours"),
        ("list_refs", "list_refs"),
        ("groups", "groups"),
        ("group_args", "group_args"),
        ("group_args_out", "group_args"),
        ("four_args_out", "four_args"),
        ("wide_args", "wide_args"),
        ("wide_args_out", "wide_args"),
        ("dense_groups", "dense_groups"),
        ("dense_args", "dense_args"),
        ("dense_args_out", "dense_args"),
        ("emitters", "emitters"),        # this step's share of each emitter (uniform)
        ("fit", "grid_fit"),             # the particles' bounds and the grid fitted to them
    ))
}


def entries(names, buffers: dict, rebind: dict | None = None) -> dict[int, object]:
    """binding number -> buffer for the variables ``names``; ``rebind`` binds some variable
    names to other buffers (a pipeline variant over a list of its own)."""
    rebind = rebind or {}
    out = {}
    for name in names:
        binding = BINDINGS[name]
        out[binding.number] = buffers[rebind.get(name, binding.buffer)]
    return out
