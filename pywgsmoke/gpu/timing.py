"""GPU time per pass: timestamp queries around compute and render passes, or the wall
clock where the adapter has none."""

from __future__ import annotations

import time

import numpy as np
import wgpu

from .device import sync


class PassTimer:
    """GPU time per compute pass.

    With the ``timestamp-query`` feature each pass named through :meth:`compute_pass` gets a
    begin and end timestamp; :meth:`read` returns milliseconds per name (summed when a name
    repeats). Without the feature it measures the wall clock of the whole submission and
    reports it under the name ``"total"`` (``gpu`` is False then).
    """

    def __init__(self, device, max_passes: int = 256):
        self.device = device
        self.max_passes = max_passes
        self.gpu = "timestamp-query" in device.features
        self._names: list[str] = []
        self._t0 = 0.0
        if self.gpu:
            self._query = device.create_query_set(type="timestamp", count=2 * max_passes)
            self._resolve = device.create_buffer(
                size=16 * max_passes,
                usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC,
            )

    def begin(self) -> None:
        """Start a new measurement (forget the passes of the last one)."""
        self._names = []
        self._t0 = time.perf_counter()

    def timestamp_writes(self, name: str) -> dict | None:
        """The ``timestamp_writes`` of the next pass, timed under ``name``; None when the
        adapter has no timestamps or the query set is full."""
        if not self.gpu or len(self._names) >= self.max_passes:
            return None
        index = len(self._names)
        self._names.append(name)
        return {
            "query_set": self._query,
            "beginning_of_pass_write_index": 2 * index,
            "end_of_pass_write_index": 2 * index + 1,
        }

    def render_pass(self, encoder, name: str, desc: dict):
        """Begin a render pass described by ``desc`` (begin_render_pass keywords), timed."""
        writes = self.timestamp_writes(name)
        if writes is None:
            return encoder.begin_render_pass(**desc)
        return encoder.begin_render_pass(timestamp_writes=writes, **desc)

    def compute_pass(self, encoder, name: str):
        """Begin a compute pass on ``encoder`` that is timed under ``name``."""
        writes = self.timestamp_writes(name)
        if writes is None:
            return encoder.begin_compute_pass(label=name)
        return encoder.begin_compute_pass(label=name, timestamp_writes=writes)

    def resolve(self, encoder) -> None:
        """Record the copy of the timestamps; call after the last timed pass."""
        if self.gpu and self._names:
            encoder.resolve_query_set(self._query, 0, 2 * len(self._names), self._resolve, 0)

    def read(self) -> dict[str, float]:
        """Milliseconds per pass name (waits for the GPU)."""
        if not self.gpu or not self._names:
            sync(self.device)
            return {"total": (time.perf_counter() - self._t0) * 1e3}
        raw = self.device.queue.read_buffer(self._resolve, 0, 16 * len(self._names))
        stamps = np.frombuffer(raw, dtype=np.uint64).reshape(-1, 2).astype(np.float64)
        # wgpu reports timestamps in nanoseconds (lavapipe included).
        period_ns = 1.0
        out: dict[str, float] = {}
        for name, (t_begin, t_end) in zip(self._names, stamps):
            out[name] = out.get(name, 0.0) + max(t_end - t_begin, 0.0) * period_ns * 1e-6
        return out


class FrameTimer(PassTimer):
    """A PassTimer sized for a rendered frame (hundreds of slice passes)."""

    def __init__(self, device, max_passes: int = 1024):
        super().__init__(device, max_passes=max_passes)


def begin_render_pass(encoder, timer, name: str, desc: dict):
    """``encoder.begin_render_pass(**desc)``, timed under ``name`` when ``timer`` is given
    (benchmarks); one ``if`` otherwise."""
    if timer is None:
        return encoder.begin_render_pass(**desc)
    return timer.render_pass(encoder, name, desc)
