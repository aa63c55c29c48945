"""GPU timing of render passes: :class:`gpu.PassTimer` extended to render passes.

The renderer's passes call :func:`begin_render_pass`, which forwards to the timer when one is
given (benchmarks) and costs one ``if`` otherwise.
"""

from __future__ import annotations

from ..gpu import PassTimer


class FrameTimer(PassTimer):
    """A PassTimer that also times render passes (same query set, same ``read()``)."""

    def __init__(self, device, max_passes: int = 1024):
        super().__init__(device, max_passes=max_passes)

    def render_pass(self, encoder, name: str, desc: dict):
        """Begin a render pass described by ``desc`` (begin_render_pass keywords), timed."""
        writes = self.timestamp_writes(name)
        if writes is None:
            return encoder.begin_render_pass(**desc)
        return encoder.begin_render_pass(timestamp_writes=writes, **desc)


def begin_render_pass(encoder, timer, name: str, desc: dict):
    """``encoder.begin_render_pass(**desc)``, timed under ``name`` when ``timer`` is given."""
    if timer is None:
        return encoder.begin_render_pass(**desc)
    return timer.render_pass(encoder, name, desc)


def begin_compute_pass(encoder, timer, name: str):
    if timer is None:
        return encoder.begin_compute_pass(label=name)
    return timer.compute_pass(encoder, name)
