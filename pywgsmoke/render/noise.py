"""The sprites' detail noise: a tileable 3D texture made at start (no asset files).

Spectral synthesis: white noise filtered in the frequency domain to a band of 2..16 periods
across the tile with amplitude falling as 1 / frequency (fBm-like), then transformed back. A
field made from a discrete Fourier series is periodic by construction, so the texture tiles
seamlessly under a repeat sampler. Its values are mapped to an even distribution over 0..1 by
rank, so an erosion threshold removes the fraction of a sprite it says.
"""

from __future__ import annotations

import numpy as np
import wgpu

from .. import gpu

#: Texels along each side of the noise tile.
NOISE_SIZE = 64
NOISE_FORMAT = wgpu.TextureFormat.r8unorm


def noise_field(size: int = NOISE_SIZE, seed: int = 7, low: float = 2.0,
                high: float = 16.0) -> np.ndarray:
    """size^3 float32 values evenly spread over 0..1, periodic along every axis; features of
    ``low`` to ``high`` periods per tile."""
    rng = np.random.default_rng(seed)
    white = rng.standard_normal((size, size, size))
    spectrum = np.fft.rfftn(white)
    k = np.fft.fftfreq(size) * size
    kz = np.fft.rfftfreq(size) * size
    freq = np.sqrt(k[:, None, None] ** 2 + k[None, :, None] ** 2 + kz[None, None, :] ** 2)
    # A smooth band (no ringing from a hard cut), amplitude ~ 1/f: large puffs with finer
    # detail on them.
    band = np.exp(-0.5 * (np.log2(np.maximum(freq, 1e-6) / np.sqrt(low * high))
                          / (0.5 * np.log2(high / low))) ** 2)
    spectrum *= band / np.maximum(freq, 1.0)
    spectrum[0, 0, 0] = 0.0
    field = np.fft.irfftn(spectrum, s=white.shape, axes=(0, 1, 2))
    ranks = np.argsort(np.argsort(field, axis=None), axis=None)
    return (ranks.reshape(field.shape) / (field.size - 1)).astype(np.float32)


def noise_texture(device):
    """(texture, view) of the noise tile on ``device``, made once per device."""

    def make():
        values = np.round(noise_field() * 255.0).astype(np.uint8)
        n = NOISE_SIZE
        tex = device.create_texture(
            label="sprite noise", size=(n, n, n), dimension="3d", format=NOISE_FORMAT,
            usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
        )
        device.queue.write_texture(
            {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)}, values.tobytes(),
            {"offset": 0, "bytes_per_row": n, "rows_per_image": n}, (n, n, n),
        )
        return tex, tex.create_view()

    return gpu.cached(device, ("texture", "sprite noise", NOISE_SIZE), make)
