"""Reading the graph's textures back (tests, diagnostics; never per frame in normal use)."""

from __future__ import annotations

import numpy as np

#: format -> (channels, numpy dtype)
_FORMATS = {
    "rgba16float": (4, np.float16),
    "depth32float": (1, np.float32),
    "rgba8unorm": (4, np.uint8),
    "rgba8unorm-srgb": (4, np.uint8),
    "bgra8unorm": (4, np.uint8),
    "bgra8unorm-srgb": (4, np.uint8),
}


def read_texture(device, texture) -> np.ndarray:
    """H x W x C array of mip 0 (float32 for float formats, uint8 for 8-bit ones); waits."""
    fmt = str(texture.format)
    if fmt not in _FORMATS:
        raise ValueError(f"read_texture: unsupported format {fmt}")
    channels, dtype = _FORMATS[fmt]
    width, height = texture.size[0], texture.size[1]
    row = width * channels * np.dtype(dtype).itemsize
    raw = device.queue.read_texture(
        {"texture": texture, "mip_level": 0, "origin": (0, 0, 0)},
        {"offset": 0, "bytes_per_row": row, "rows_per_image": height},
        (width, height, 1),
    )
    data = np.frombuffer(raw, dtype).reshape(height, width, channels)
    return data.astype(np.float32) if dtype != np.uint8 else data.copy()
