"""wgsl/sim/sph/lanes/groups.wgsl in numpy: the sorted ranges the density groups are cut from.

The GPU forms the density groups in the lane path's grid_order_copy
(wgsl/sim/sph/lanes/order_copy.wgsl); this
twin serves
``tools/ceiling.py``, which replays the density passes' searches to count their work, and the
tests, which check the GPU's group lists against it.
"""

from __future__ import annotations

import numpy as np


def group_ranges(keys, starts, dims_x: int, wide_cell: int):
    """(first, end, wide) of the range each cell in ``keys`` is cut into groups from.

    ``starts`` is the StartIndexList (num_cells + 1 entries, sorted indices), ``dims_x`` the
    grid's cells along x, ``wide_cell`` SimParams.wide_cell. A cell of ``wide_cell`` or more
    particles is its own range (``wide``); otherwise its range covers it and its x-neighbour
    of the pair (2m, 2m + 1) of its row when that one is not so full either, else the cell
    alone.
    """
    key = np.asarray(keys, dtype=np.int64)
    starts = np.asarray(starts, dtype=np.int64)
    lo, hi = starts[key], starts[key + 1]
    x = key % dims_x
    has_pair = (x | 1) < dims_x
    partner = np.where(has_pair, np.where((x & 1) == 0, key + 1, key - 1), key)
    plo, phi = starts[partner], starts[partner + 1]
    wide = hi - lo >= wide_cell
    pair = has_pair & ~wide & (phi - plo < wide_cell)
    return np.where(pair, np.minimum(lo, plo), lo), np.where(pair, np.maximum(hi, phi), hi), wide
