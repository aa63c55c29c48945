"""Storage buffers: made, filled from numpy and read back."""

from __future__ import annotations

import numpy as np
import wgpu


def storage_buffer(device, size: int, *, label: str = "", extra_usage: int = 0):
    """A storage buffer of ``size`` bytes (at least 16) that can be copied to and from."""
    usage = (
        wgpu.BufferUsage.STORAGE
        | wgpu.BufferUsage.COPY_SRC
        | wgpu.BufferUsage.COPY_DST
        | extra_usage
    )
    return device.create_buffer(label=label, size=max(16, int(size)), usage=usage)


def upload(device, data, *, label: str = "", extra_usage: int = 0):
    """A storage buffer holding ``data`` (a numpy array or bytes)."""
    raw = data.tobytes() if isinstance(data, np.ndarray) else bytes(data)
    buf = storage_buffer(device, max(len(raw), 16), label=label, extra_usage=extra_usage)
    if raw:
        device.queue.write_buffer(buf, 0, raw)
    return buf


def download(device, buffer, dtype, count: int | None = None, offset: int = 0) -> np.ndarray:
    """Read ``count`` elements of ``dtype`` from ``buffer`` at byte ``offset`` (waits)."""
    dtype = np.dtype(dtype)
    if count is None:
        count = (buffer.size - offset) // dtype.itemsize
    if count == 0:
        return np.zeros(0, dtype)
    raw = device.queue.read_buffer(buffer, offset, count * dtype.itemsize)
    return np.frombuffer(raw, dtype=dtype, count=count).copy()
