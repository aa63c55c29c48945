"""The render graph's resources: every texture, the samplers and the frame's uniform buffer.

The passes hold no textures of their own; they read and write these by name
(:meth:`RenderGraph.resource`). ``generation`` counts the times textures were made again (a
resize, a new smoke volume): the Renderer binds its passes again when it moves. Sizes are
(width, height) in pixels, (nx, ny, nz) texels for 3D textures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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

#: Resources every pass may bind that are no part of the frame's data flow: the frame block
#: (bound as ``frame`` and ``switches``) and the samplers.
FIXED = ("frame", "linear_sampler", "shadow_sampler", "noise_sampler")
#: What the graph holds before any pass runs (made once, never drawn into).
MADE_BY_GRAPH = ("noise",)


@dataclass(frozen=True)
class Target:
    """One texture of the graph: ``name`` is what the passes and bindings call it."""

    name: str
    texture: object  # GPUTexture
    view: object     # GPUTextureView of the whole texture
    format: str
    size: tuple      # (width, height) px, or (nx, ny, nz) texels for a 3D texture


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
    """Owns the textures of one Renderer, each a :class:`Target` under its name.

    - ``shadow_map``: depth32float, ``shadow_map_size``^2, light NDC depth of the opaque scene.
    - ``light_buffer``: rgba16float, ``light_buffer_size``^2, rgb = 1 - transmitted sunlight,
      a = nearest smoke depth from the sun; ``light_blurred``: its twin, the target of the
      blur between slices (RenderParams.light_blur), copied back.
    - ``scene_depth``: depth32float at ``eye_size``, eye NDC depth of the opaque scene.
    - ``eye_buffer``: rgba16float at ``eye_size`` (``eye_scale`` times the output size),
      premultiplied linear HDR smoke; ``eye_place``: its twin, where that smoke is (r: view
      depth m times the opacity, a: the opacity) for the composite's fine edge
      (RenderParams.fine_edge).
    - ``scene_color``, ``hdr``: rgba16float at the output size (linear HDR).
    - ``inscatter``: rgba16float at ``eye_size``, sunlight scattered by the air toward the
      eye (linear HDR).
    - ``occlusion``, ``shafts``: rgba16float at ``shaft_scale`` times the output size.
    - ``output``: rgba8unorm-srgb at the output size, for render() without a target.
    - ``volume``: rgba16float 3D over the box (``set_volume``): r = sky visibility, g = the
      smoke's extinction (1/m); ``volume_cells``: the u32 fixed-point sums it is made from,
      ``volume_table``: their summed-area table per horizontal layer (buffers).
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
        self.noise_sampler = device.create_sampler(
            label="noise repeat", mag_filter="linear", min_filter="linear",
            mipmap_filter="linear", address_mode_u="repeat", address_mode_v="repeat",
            address_mode_w="repeat",
        )
        self.textures: dict[str, Target] = {}
        noise, noise_view = noise_texture(device)
        self.noise = self._add(Target("noise", noise, noise_view, noise.format,
                                      tuple(noise.size)))
        n = params.shadow_map_size
        self.shadow_map = self._texture("shadow_map", (n, n), DEPTH_FORMAT)
        n = params.light_buffer_size
        self.light_buffer = self._texture("light_buffer", (n, n), HDR_FORMAT, _TU.COPY_DST)
        self.light_blurred = self._texture("light_blurred", (n, n), HDR_FORMAT)
        self.volume_dims = (0, 0, 0)
        self.set_volume((2, 2, 2))
        self.size = (0, 0)
        self.resize(size)

    def resource(self, name: str):
        """What a binding named ``name`` binds: a texture's view, a buffer or a sampler."""
        target = self.textures.get(name)
        if target is not None:
            return target.view
        if name == "frame":
            return self.uniforms
        if name in ("linear_sampler", "shadow_sampler", "noise_sampler", "volume_cells",
                    "volume_table"):
            return getattr(self, name)
        raise KeyError(f"the render graph has no resource {name!r}")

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
            label="volume", size=dims, dimension="3d", format=HDR_FORMAT,
            usage=_TU.STORAGE_BINDING | _TU.TEXTURE_BINDING | _TU.COPY_SRC,
        )
        self.volume = self._add(Target("volume", tex, tex.create_view(), HDR_FORMAT, dims))
        self.generation += 1
        return True

    def _add(self, target: Target) -> Target:
        self.textures[target.name] = target
        return target

    def _texture(self, name: str, size, fmt, extra: int = 0) -> Target:
        tex = self.device.create_texture(
            label=name, size=(size[0], size[1], 1), format=fmt,
            usage=_TU.RENDER_ATTACHMENT | _TU.TEXTURE_BINDING | _TU.COPY_SRC | extra,
        )
        return self._add(Target(name, tex, tex.create_view(), fmt, tuple(size)))

    def resize(self, size) -> bool:
        """Make the output-sized textures ``size`` (width, height); True if anything changed."""
        size = check_size(self.device, size)
        if size == self.size:
            return False
        self.size = size
        self.eye_size = tuple(max(1, math.ceil(s * self.params.eye_scale)) for s in size)
        self.scene_depth = self._texture("scene_depth", self.eye_size, DEPTH_FORMAT)
        self.scene_color = self._texture("scene_color", size, HDR_FORMAT)
        self.eye_buffer = self._texture("eye_buffer", self.eye_size, HDR_FORMAT)
        self.eye_place = self._texture("eye_place", self.eye_size, HDR_FORMAT)
        self.inscatter = self._texture("inscatter", self.eye_size, HDR_FORMAT)
        self.hdr = self._texture("hdr", size, HDR_FORMAT)
        self.output = self._texture("output", size, OUTPUT_FORMAT)
        self.shaft_size = tuple(max(1, math.ceil(s * self.params.shaft_scale)) for s in size)
        self.occlusion = self._texture("occlusion", self.shaft_size, HDR_FORMAT)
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
