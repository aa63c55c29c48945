"""The sprites' detail noise: a tileable 3D texture made at start (no asset files).

Spectral synthesis: white noise filtered in the frequency domain to a band of 2..16 periods
across the tile with amplitude falling as 1 / frequency (fBm-like), then transformed back. A
field made from a discrete Fourier series is periodic by construction, so the texture tiles
seamlessly under a repeat sampler. Its values are mapped to an even distribution over 0..1 by
rank, so an erosion threshold removes the fraction of a sprite it says. The texture has its
full mip chain (2 x 2 x 2 averages, which tile as the base does): the slices pick the level
whose texels match a sprite's size on screen, so detail finer than a pixel does not alias into
shimmer as the smoke moves.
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


def mip_chain(field: np.ndarray) -> list[np.ndarray]:
    """The field and its 2 x 2 x 2 box averages down to 1^3."""
    levels = [field]
    while levels[-1].shape[0] > 1:
        f = levels[-1]
        n = f.shape[0] // 2
        levels.append(f.reshape(n, 2, n, 2, n, 2).mean(axis=(1, 3, 5)))
    return levels


def noise_texture(device):
    """(texture, view) of the noise tile on ``device`` with its mip chain, made once per
    device."""

    def make():
        levels = mip_chain(noise_field())
        n = NOISE_SIZE
        tex = device.create_texture(
            label="sprite noise", size=(n, n, n), dimension="3d", format=NOISE_FORMAT,
            mip_level_count=len(levels),
            usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
        )
        for level, values in enumerate(levels):
            m = values.shape[0]
            data = np.round(values * 255.0).astype(np.uint8)
            device.queue.write_texture(
                {"texture": tex, "mip_level": level, "origin": (0, 0, 0)}, data.tobytes(),
                {"offset": 0, "bytes_per_row": m, "rows_per_image": m}, (m, m, m),
            )
        return tex, tex.create_view()

    return gpu.cached(device, ("texture", "sprite noise", NOISE_SIZE), make)
