"""LightBlurPass: the light buffer blurred after a slice's light pass (RenderParams.light_blur).

Draws ``graph.light_buffer`` blurred into ``graph.light_blurred`` and copies it back, so the
next slice and every later pass read the one light buffer. Called by :class:`SlicePass`
between slices; its cost grows with the slice count (one pass and one copy each).
"""

from __future__ import annotations

from .fullscreen import FullscreenPass
from .graph import HDR_FORMAT, color_target


class LightBlurPass(FullscreenPass):
    SHADER = "render/light_blur.wgsl"

    def __init__(self, device, graph):
        super().__init__(device, graph)
        self.blur_pipeline = self.pipeline("fs_blur", [color_target(HDR_FORMAT)],
                                           label="light blur")

    def _rebind(self) -> None:
        g = self.graph
        self.blur_group = self.bind(self.blur_pipeline, {
            0: g.uniforms, 1: g.light_buffer[1], 2: g.linear_sampler,
        })
        self.desc = {"label": "light blur", "color_attachments": [{
            "view": g.light_blurred[1], "load_op": "clear", "store_op": "store",
            "clear_value": (0.0, 0.0, 0.0, 1.0),
        }]}
        n = g.light_buffer[0].size[0]
        self.copy = (
            {"texture": g.light_blurred[0], "mip_level": 0, "origin": (0, 0, 0)},
            {"texture": g.light_buffer[0], "mip_level": 0, "origin": (0, 0, 0)},
            (n, n, 1),
        )

    def encode(self, encoder, timer=None, fast=None) -> None:
        """Blur and copy back; ``fast``: a :class:`fastpass.FastPass` of ``self.desc``."""
        self.refresh()
        if fast is not None:
            fast.draw(encoder, self.blur_pipeline, self.blur_group, 3)
        else:
            self.draw(encoder, timer, "light_blur", self.desc, self.blur_pipeline,
                      self.blur_group)
        encoder.copy_texture_to_texture(*self.copy)
