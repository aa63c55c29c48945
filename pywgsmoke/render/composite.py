"""CompositePass: HDR composite (RGBA16F) then tone mapping into the target.

Composite: ``scene_color * (1 - eye.a) + eye.rgb`` plus the light in the air (the
in-scattering, or the radial shafts times the sun); the eye buffer is premultiplied, and it
and the in-scattering are brought up from the eye buffer's size by depth-aware weights
(RenderParams.depth_upsample) or bilinearly. Tone mapping: exposure and a tone curve (AgX, or
the report's ACES fit); the target may be an -srgb format (hardware encoding) or a plain unorm
one (the shader encodes). One tone-mapping pipeline per target format, made on first use.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass, color_pass
from .graph import HDR_FORMAT, color_target
from .noise import NOISE_SIZE

#: Renderer.view names: what the target shows. "final" is the frame; the others show one of the
#: graph's textures (diagnostics): the shadow map, the light buffer (transmitted light), the
#: radial sun shafts' occlusion image, the ray-marched in-scattering (eye buffer size).
VIEWS = ("final", "shadow_map", "light_buffer", "occlusion", "inscatter")


class CompositePass(FullscreenPass):
    SHADER = "render/composite.wgsl"
    VARIABLES = {
        "fs_composite": ("frame", "switches", "scene_color", "eye_buffer", "shafts",
                         "linear_sampler", "scene_depth", "inscatter", "noise",
                         "noise_sampler", "eye_place"),
        "fs_tonemap": ("hdr_image",),
        "fs_view_depth": ("view_depth",),
        "fs_view_color": ("view_color",),
    }
    reads = ("scene_color", "eye_buffer", "eye_place", "noise", "shafts", "scene_depth",
             "inscatter", "shadow_map", "light_buffer", "occlusion")
    writes = ("hdr", "target")

    #: RenderParams.tone_map -> the shader's TONE_MAP constant
    TONE_MAPS = {"aces": 0, "agx": 1}

    def __init__(self, device, graph, exposure: float, tone_map: str = "agx",
                 contrast: float = 1.0, detail_octaves: int = 1):
        super().__init__(device, graph)
        self.exposure = float(exposure)
        self.tone_map = tone_map
        self.contrast = float(contrast)
        self.set_detail_octaves(detail_octaves)
        self._tonemap: dict[str, tuple] = {}
        self._target_descs: dict[int, tuple] = {}

    def set_detail_octaves(self, octaves: int) -> None:
        """The detail noise's octaves (RenderParams.detail_octaves), a pipeline constant of the
        composite's fine edge. Bind again after a change."""
        self.detail_octaves = octaves
        self.composite_pipeline = self.pipeline(
            "fs_composite", [color_target(HDR_FORMAT)],
            constants={"NOISE_TEXELS": NOISE_SIZE, "DETAIL_OCTAVES": octaves})

    def set_exposure(self, exposure: float, tone_map: str | None = None,
                     contrast: float | None = None) -> None:
        """New exposure, tone curve and contrast (pipeline constants of the tone map): its
        pipelines are made again."""
        self.exposure = float(exposure)
        self.tone_map = tone_map or self.tone_map
        self.contrast = self.contrast if contrast is None else float(contrast)
        self._tonemap.clear()

    def bind(self, frame) -> None:
        self.composite_group = self.bind_group(self.composite_pipeline, "fs_composite")
        self.composite_desc = color_pass("composite", self.graph.hdr)
        # The tone map's and the views' pipelines and groups, per target format, are made
        # again on first use.
        self._tonemap.clear()
        self._target_descs.clear()

    def _tonemap_for(self, fmt: str) -> tuple:
        hit = self._tonemap.get(fmt)
        if hit is None:
            srgb = 1.0 if str(fmt).endswith("srgb") else 0.0
            pipeline = self.pipeline(
                "fs_tonemap", [color_target(fmt)],
                constants={"TARGET_IS_SRGB": srgb, "EXPOSURE": self.exposure,
                           "TONE_MAP": self.TONE_MAPS[self.tone_map],
                           "TONE_CONTRAST": self.contrast},
            )
            hit = (pipeline, self.bind_group(pipeline, "fs_tonemap"))
            self._tonemap[fmt] = hit
        return hit

    def _view_for(self, fmt: str, view: str) -> tuple:
        key = f"{fmt}/{view}"
        hit = self._tonemap.get(key)
        if hit is None:
            srgb = 1.0 if str(fmt).endswith("srgb") else 0.0
            if view == "shadow_map":
                entry, constants = "fs_view_depth", {}
            else:
                invert = 1.0 if view == "light_buffer" else 0.0
                entry, constants = "fs_view_color", {"VIEW_INVERT": invert}
            pipeline = self.pipeline(entry, [color_target(fmt)],
                                     constants={"TARGET_IS_SRGB": srgb, **constants})
            group = self.bind_group(pipeline, entry, {"view": self.graph.resource(view)})
            hit = (pipeline, group)
            self._tonemap[key] = hit
        return hit

    def encode(self, encoder, frame, timer=None) -> None:
        """Composite and tone-map into the frame's target; or, for another view (VIEWS),
        show that texture there instead."""
        target_view = frame.target_view
        if frame.view == "final":
            self.draw(encoder, timer, "composite", self.composite_desc, self.composite_pipeline,
                      self.composite_group)
            pipeline, group = self._tonemap_for(frame.target_format)
        else:
            pipeline, group = self._view_for(frame.target_format, frame.view)
        # Descriptors per target view, reused while the view lives (a window's view changes
        # every frame: then the dict is rebuilt, which is cheap).
        cached = self._target_descs.get(id(target_view))
        if cached is None or cached[0] is not target_view:
            if len(self._target_descs) > 8:
                self._target_descs.clear()
            desc = {"label": "tonemap", "color_attachments": [{
                "view": target_view, "load_op": "clear", "store_op": "store",
                "clear_value": (0.0, 0.0, 0.0, 1.0),
            }]}
            cached = (target_view, desc)
            self._target_descs[id(target_view)] = cached
        self.draw(encoder, timer, "tonemap", cached[1], pipeline, group)
