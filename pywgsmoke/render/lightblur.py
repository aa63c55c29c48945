"""LightBlurPass: the light buffer blurred after a slice's light pass (RenderParams.light_blur).

Draws ``graph.light_buffer`` blurred into ``graph.light_blurred`` and copies it back, so the
next slice and every later pass read the one light buffer. Recorded by :class:`SlicePass`
between slices; its cost grows with the slice count (one pass and one copy each).
"""

from __future__ import annotations

from .fullscreen import FullscreenPass, color_pass
from .graph import HDR_FORMAT, color_target


class LightBlurPass(FullscreenPass):
    SHADER = "render/light_blur.wgsl"
    VARIABLES = {"fs_blur": ("frame", "light_buffer", "linear_sampler")}
    reads = ("light_buffer",)
    writes = ("light_blurred", "light_buffer")

    def __init__(self, device, graph):
        super().__init__(device, graph)
        self.blur_pipeline = self.pipeline("fs_blur", [color_target(HDR_FORMAT)],
                                           label="light blur")

    def bind(self, frame=None) -> None:
        g = self.graph
        self.group = self.bind_group(self.blur_pipeline, "fs_blur")
        self.desc = color_pass("light blur", g.light_blurred)
        self.copy = (
            {"texture": g.light_blurred.texture, "mip_level": 0, "origin": (0, 0, 0)},
            {"texture": g.light_buffer.texture, "mip_level": 0, "origin": (0, 0, 0)},
            (*g.light_buffer.size, 1),
        )

    def encode(self, encoder, frame=None, timer=None, fast=None) -> None:
        """Blur and copy back; ``fast``: a :class:`fastpass.FastPass` of ``self.desc``."""
        if fast is not None:
            fast.draw(encoder, self.blur_pipeline, self.group, 3)
        else:
            self.draw(encoder, timer, "light_blur", self.desc, self.blur_pipeline, self.group)
        encoder.copy_texture_to_texture(*self.copy)
