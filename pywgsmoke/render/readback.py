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


def resample(image: np.ndarray, size) -> np.ndarray:
    """A 2-D float array resampled bilinearly to ``size`` (width, height) px, pixel centres
    aligned (edges clamped): the same picture at another resolution."""
    image = np.asarray(image, np.float32)
    h, w = image.shape
    width, height = size
    if (w, h) == (width, height):
        return image.copy()

    def axis(n_out, n_in):
        x = np.clip((np.arange(n_out) + 0.5) * (n_in / n_out) - 0.5, 0.0, n_in - 1.0)
        lo = np.floor(x).astype(int)
        hi = np.minimum(lo + 1, n_in - 1)
        return lo, hi, (x - lo).astype(np.float32)

    x0, x1, fx = axis(width, w)
    y0, y1, fy = axis(height, h)
    rows = image[y0] * (1 - fy)[:, None] + image[y1] * fy[:, None]
    return rows[:, x0] * (1 - fx)[None, :] + rows[:, x1] * fx[None, :]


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
