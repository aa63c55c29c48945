"""InScatterPass: sunlight scattered by the air toward the eye, ray-marched at the eye
buffer's size into ``graph.inscatter`` (RenderParams.shafts = "march").

Each pixel marches its ray through a haze around the box up to the opaque scene, summing the
sunlight that the shadow map and the light buffer let through, dimmed by the smoke between
the point and the eye (the smoke volume): the shadows of the spheres and of the smoke show in
the air. The composite upsamples it with the eye buffer's depth-aware weights and adds it.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass, color_pass
from .graph import HDR_FORMAT, color_target


class InScatterPass(FullscreenPass):
    SHADER = "render/inscatter.wgsl"
    VARIABLES = {"fs_inscatter": ("frame", "scene_depth", "shadow_map", "shadow_sampler",
                                  "light_buffer", "linear_sampler", "volume")}
    reads = ("scene_depth", "shadow_map", "light_buffer", "volume")
    writes = ("inscatter",)
    when = 'shafts = "march", or the inscatter view'

    def __init__(self, device, graph, steps: int = 48):
        super().__init__(device, graph)
        self.set_steps(steps)

    def set_steps(self, steps: int) -> None:
        """Steps along each ray (RenderParams.shaft_samples), a pipeline constant."""
        self.march_pipeline = self.pipeline("fs_inscatter", [color_target(HDR_FORMAT)],
                                            constants={"MARCH_STEPS": steps})

    def wanted(self, frame) -> bool:
        return frame.params.shafts == "march" or frame.view == "inscatter"

    def bind(self, frame) -> None:
        self.group = self.bind_group(self.march_pipeline, "fs_inscatter")
        self.desc = color_pass("in-scattering", self.graph.inscatter)

    def encode(self, encoder, frame, timer=None) -> None:
        self.draw(encoder, timer, "inscatter", self.desc, self.march_pipeline, self.group)
