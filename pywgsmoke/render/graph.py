"""The render graph's resources: every texture, the samplers and the frame's uniform buffer.

The passes hold no textures of their own; they read and write these by name and rebuild their
bind groups when ``generation`` changes (after a resize). Sizes are (width, height) in pixels.
"""

from __future__ import annotations

import math

import wgpu

from .. import gpu
from .frame import FRAME
from .noise import noise_texture
from .params import RenderParams

HDR_FORMAT = wgpu.TextureFormat.rgba16float
DEPTH_FORMAT = wgpu.TextureFormat.depth32float
#: The format of the renderer's own output (when render() gets no target).
OUTPUT_FORMAT = wgpu.TextureFormat.rgba8unorm_srgb

_TU = wgpu.TextureUsage


def check_size(device, size, what: str = "size") -> tuple[int, int]:
    """(width, height) as ints; ValueError when zero, negative or above the device's limit."""
    try:
        width, height = (int(v) for v in size)
        ok = all(float(v) == int(v) for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be (width, height) integers, got {size!r}") from None
    limit = device.limits["max-texture-dimension-2d"]
    if not ok or not (1 <= width <= limit and 1 <= height <= limit):
        raise ValueError(f"{what}={tuple(size)!r} outside 1..{limit} pixels per side (the device's "
                         "max-texture-dimension-2d)")
    return width, height


class RenderGraph:
    """Owns the textures of one Renderer.

    - ``shadow_map``: depth32float, ``shadow_map_size``^2, light NDC depth of the opaque scene.
    - ``light_buffer``: rgba16float, ``light_buffer_size``^2, rgb = 1 - transmitted sunlight,
      a = nearest smoke depth from the sun; ``light_blurred``: its twin, the target of the
      blur between slices (RenderParams.light_blur), copied back.
    - ``scene_depth``: depth32float at ``eye_size``, eye NDC depth of the opaque scene.
    - ``eye_buffer``: rgba16float at ``eye_size`` (``eye_scale`` times the output size),
      premultiplied linear HDR smoke.
    - ``scene_color``, ``hdr``: rgba16float at the output size (linear HDR).
    - ``inscatter``: rgba16float at ``eye_size``, sunlight scattered by the air toward the
      eye (linear HDR).
    - ``occlusion``, ``shafts``: rgba16float at ``shaft_scale`` times the output size.
    - ``output``: rgba8unorm-srgb at the output size, for render() without a target.
    - ``volume``: rgba16float 3D over the box (``set_volume``): r = sky visibility, g = the
      smoke's extinction (1/m); ``volume_cells``: the u32 fixed-point sums it is made from,
      ``volume_table``: their summed-area table per horizontal layer.
    - ``noise``: r8unorm 3D, the sprites' tileable detail noise (:mod:`.noise`), sampled
      with ``noise_sampler`` (repeat).
    """

    def __init__(self, device, size, params: RenderParams):
        self.device = device
        self.params = params
        self.generation = 0
        limit = device.limits["max-texture-dimension-2d"]
        for name in ("light_buffer_size", "shadow_map_size"):
            if getattr(params, name) > limit:
                raise ValueError(f"RenderParams.{name}={getattr(params, name)} above the device's "
                                 f"max-texture-dimension-2d {limit}")
        # Bound twice: a uniform for its values, read-only storage for what the shaders branch
        # on (wgsl/render/frame.wgsl).
        self.uniforms = device.create_buffer(
            label="frame block", size=FRAME.size,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST,
        )
        self.linear_sampler = device.create_sampler(
            label="linear clamp", mag_filter="linear", min_filter="linear",
            address_mode_u="clamp-to-edge", address_mode_v="clamp-to-edge",
        )
        # Filtered comparison: each lookup is a bilinear 2x2 percentage-closer filter.
        self.shadow_sampler = device.create_sampler(
            label="shadow compare", mag_filter="linear", min_filter="linear", compare="less-equal",
        )
        n = params.shadow_map_size
        self.shadow_map = self._texture("shadow map", (n, n), DEPTH_FORMAT)
        self.noise_sampler = device.create_sampler(
            label="noise repeat", mag_filter="linear", min_filter="linear",
            mipmap_filter="linear", address_mode_u="repeat", address_mode_v="repeat",
            address_mode_w="repeat",
        )
        self.noise = noise_texture(device)
        n = params.light_buffer_size
        self.light_buffer = self._texture("light buffer", (n, n), HDR_FORMAT, _TU.COPY_DST)
        self.light_blurred = self._texture("light buffer blurred", (n, n), HDR_FORMAT)
        self.volume_dims = (0, 0, 0)
        self.set_volume((2, 2, 2))
        self.size = (0, 0)
        self.resize(size)

    def set_volume(self, dims) -> bool:
        """Make the smoke volume ``dims`` (nx, ny, nz) cells; True if anything changed."""
        dims = tuple(int(d) for d in dims)
        if dims == self.volume_dims:
            return False
        self.volume_dims = dims
        cells = dims[0] * dims[1] * dims[2]
        self.volume_cells = gpu.storage_buffer(self.device, 4 * cells, label="volume cells")
        self.volume_table = gpu.storage_buffer(self.device, 4 * cells, label="volume tables")
        tex = self.device.create_texture(
            label="smoke volume", size=dims, dimension="3d", format=HDR_FORMAT,
            usage=_TU.STORAGE_BINDING | _TU.TEXTURE_BINDING | _TU.COPY_SRC,
        )
        self.volume = (tex, tex.create_view())
        self.generation += 1
        return True

    def _texture(self, label: str, size, fmt, extra: int = 0):
        tex = self.device.create_texture(
            label=label, size=(size[0], size[1], 1), format=fmt,
            usage=_TU.RENDER_ATTACHMENT | _TU.TEXTURE_BINDING | _TU.COPY_SRC | extra,
        )
        return tex, tex.create_view()

    def resize(self, size) -> bool:
        """Make the output-sized textures ``size`` (width, height); True if anything changed."""
        size = check_size(self.device, size)
        if size == self.size:
            return False
        self.size = size
        self.eye_size = tuple(max(1, math.ceil(s * self.params.eye_scale)) for s in size)
        self.scene_depth = self._texture("scene depth", self.eye_size, DEPTH_FORMAT)
        self.scene_color = self._texture("scene colour", size, HDR_FORMAT)
        self.eye_buffer = self._texture("eye buffer", self.eye_size, HDR_FORMAT)
        self.inscatter = self._texture("in-scattering", self.eye_size, HDR_FORMAT)
        self.hdr = self._texture("hdr composite", size, HDR_FORMAT)
        self.output = self._texture("output", size, OUTPUT_FORMAT)
        self.shaft_size = tuple(max(1, math.ceil(s * self.params.shaft_scale)) for s in size)
        self.occlusion = self._texture("shaft occlusion", self.shaft_size, HDR_FORMAT)
        self.shafts = self._texture("shafts", self.shaft_size, HDR_FORMAT)
        self.generation += 1
        return True

    @property
    def aspect(self) -> float:
        return self.size[0] / self.size[1]


def color_target(fmt, blend=None) -> dict:
    target = {"format": fmt, "write_mask": wgpu.ColorWrite.ALL}
    if blend is not None:
        target["blend"] = blend
    return target
