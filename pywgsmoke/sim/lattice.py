"""The emitter disc's lattice: where the report's layers put their particles."""

from __future__ import annotations

import math

import numpy as np


def disc_lattice(radius: float, spacing: float) -> np.ndarray:
    """Square-lattice points (u, v) of ``spacing`` inside a disc of ``radius``, metres, in the
    disc's own plane; always at least the centre. Shape (n, 2), float32, sorted by radius."""
    n = int(math.floor(radius / spacing))
    ticks = np.arange(-n, n + 1, dtype=np.float64) * spacing
    u, v = np.meshgrid(ticks, ticks, indexing="ij")
    pts = np.stack([u.ravel(), v.ravel()], axis=1)
    r2 = (pts**2).sum(axis=1)
    pts = pts[r2 <= radius * radius * (1 + 1e-9)]
    order = np.lexsort((pts[:, 1], pts[:, 0], (pts**2).sum(axis=1)))
    return pts[order].astype(np.float32)
