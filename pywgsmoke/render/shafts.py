"""SunShaftsPass: volumetric light scattering as a post-process (GPU Gems 3, ch. 13).

At ``shaft_scale`` times the output size: an occlusion image (sun white, open sky dark blue,
opaque objects and smoke black, from ``scene_depth`` and the eye buffer's coverage) into
``graph.occlusion``, then a radial blur toward the sun's screen position (``Frame.sun_uv``,
+Y down) into ``graph.shafts``, which the composite adds. Off when the sun is behind the
viewer.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass, color_pass
from .graph import HDR_FORMAT, color_target


class SunShaftsPass(FullscreenPass):
    SHADER = "render/shafts.wgsl"
    VARIABLES = {
        "fs_occlusion": ("frame", "scene_depth", "eye_buffer", "linear_sampler"),
        "fs_blur": ("frame", "linear_sampler", "occlusion"),
    }
    reads = ("scene_depth", "eye_buffer")
    writes = ("occlusion", "shafts")
    when = 'shafts = "radial", or the occlusion view'

    def __init__(self, device, graph, samples: int = 64):
        super().__init__(device, graph)
        self.occlusion_pipeline = self.pipeline("fs_occlusion", [color_target(HDR_FORMAT)])
        self.set_samples(samples)

    def set_samples(self, samples: int) -> None:
        """The blur's sample count (RenderParams.shaft_samples), a pipeline constant."""
        self.blur_pipeline = self.pipeline("fs_blur", [color_target(HDR_FORMAT)],
                                           constants={"SHAFT_SAMPLES": samples})

    def wanted(self, frame) -> bool:
        return frame.params.shafts == "radial" or frame.view == "occlusion"

    def bind(self, frame) -> None:
        self.occlusion_group = self.bind_group(self.occlusion_pipeline, "fs_occlusion")
        self.blur_group = self.bind_group(self.blur_pipeline, "fs_blur")
        self.occlusion_desc = color_pass("shaft occlusion", self.graph.occlusion)
        self.blur_desc = color_pass("shaft blur", self.graph.shafts)

    def encode(self, encoder, frame, timer=None) -> None:
        self.draw(encoder, timer, "shaft_occlusion", self.occlusion_desc,
                  self.occlusion_pipeline, self.occlusion_group)
        self.draw(encoder, timer, "shaft_blur", self.blur_desc, self.blur_pipeline,
                  self.blur_group)
