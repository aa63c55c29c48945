"""PassRecorder: consecutive compute dispatches of one encoder in shared passes."""

from __future__ import annotations

from .timing import PassTimer


class PassRecorder:
    """The compute work of one command encoder: consecutive dispatches share a compute pass
    (WebGPU orders the dispatches of a pass as it orders passes, each dispatch being a usage
    scope of its own), which saves a pass's begin and end per dispatch: Python calls and
    wgpu's tracking. Under a :class:`PassTimer` each dispatch gets a pass of its own, for its
    timestamps. Buffer clears and copies end the open pass (they are encoder commands);
    :meth:`close` ends it before the encoder is finished or used directly.
    """

    def __init__(self, encoder, timer: PassTimer | None = None):
        self.encoder, self.timer = encoder, timer
        self._open = None

    def dispatch(self, label: str, pipeline, bind_group, groups=None, indirect=None,
                 offsets=None) -> None:
        """``groups`` (x, y, z) workgroups, or ``indirect`` (buffer, byte offset); ``offsets``
        the bind group's dynamic offsets (bytes), if it has any."""
        if self.timer is not None:
            cpass = self.timer.compute_pass(self.encoder, label)
        else:
            if self._open is None:
                self._open = self.encoder.begin_compute_pass(label=label)
            cpass = self._open
        cpass.set_pipeline(pipeline)
        if offsets is None:
            cpass.set_bind_group(0, bind_group)
        else:
            cpass.set_bind_group(0, bind_group, offsets)
        if indirect is not None:
            cpass.dispatch_workgroups_indirect(*indirect)
        else:
            cpass.dispatch_workgroups(*groups)
        if self.timer is not None:
            cpass.end()

    def clear_buffer(self, buffer, offset: int = 0, size: int | None = None) -> None:
        self.close()
        self.encoder.clear_buffer(buffer, offset, size)

    def copy_buffer_to_buffer(self, source, source_offset: int, destination,
                              destination_offset: int, size: int) -> None:
        self.close()
        self.encoder.copy_buffer_to_buffer(source, source_offset, destination,
                                           destination_offset, size)

    def close(self) -> None:
        if self._open is not None:
            self._open.end()
            self._open = None
