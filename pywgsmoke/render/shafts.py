"""SunShaftsPass: volumetric light scattering as a post-process (GPU Gems 3, ch. 13).

At ``shaft_scale`` times the output size: an occlusion image (sun white, open sky dark blue,
opaque objects and smoke black, from ``scene_depth`` and the eye buffer's coverage), then a
radial blur toward the sun's screen position (``Frame.sun_uv``, +Y down) into
``graph.shafts``, which the composite adds. Off when the sun is behind the viewer.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass
from .graph import HDR_FORMAT, color_target


class SunShaftsPass(FullscreenPass):
    SHADER = "render/shafts.wgsl"

    def __init__(self, device, graph, samples: int = 64):
        super().__init__(device, graph)
        self.occlusion_pipeline = self.pipeline("fs_occlusion", [color_target(HDR_FORMAT)])
        self.set_samples(samples)

    def set_samples(self, samples: int) -> None:
        """The blur's sample count (RenderParams.shaft_samples), a pipeline constant."""
        self.blur_pipeline = self.pipeline("fs_blur", [color_target(HDR_FORMAT)],
                                           constants={"SHAFT_SAMPLES": samples})
        self.invalidate()

    def _rebind(self) -> None:
        g = self.graph
        self.occlusion_group = self.bind(self.occlusion_pipeline, {
            0: g.uniforms, 1: g.scene_depth[1], 2: g.eye_buffer[1], 3: g.linear_sampler,
        })
        self.blur_group = self.bind(self.blur_pipeline, {
            0: g.uniforms, 3: g.linear_sampler, 4: g.occlusion[1],
        })

        def target(view, label):
            return {"label": label, "color_attachments": [{
                "view": view, "load_op": "clear", "store_op": "store",
                "clear_value": (0.0, 0.0, 0.0, 1.0),
            }]}

        self.occlusion_desc = target(g.occlusion[1], "shaft occlusion")
        self.blur_desc = target(g.shafts[1], "shaft blur")

    def encode(self, encoder, timer=None) -> None:
        self.refresh()
        self.draw(encoder, timer, "shaft_occlusion", self.occlusion_desc,
                  self.occlusion_pipeline, self.occlusion_group)
        self.draw(encoder, timer, "shaft_blur", self.blur_desc, self.blur_pipeline,
                  self.blur_group)
