"""SunShaftsPass: volumetric light scattering as a post-process (GPU Gems 3, ch. 13).

At ``shaft_scale`` times the output size: an occlusion image (sun white, open sky dark blue,
opaque objects and smoke black, from ``scene_depth`` and the eye buffer's coverage), then a
radial blur toward the sun's screen position (``Frame.sun_screen``, uv +Y down) into
``graph.shafts``, which the composite adds. Off when the sun is behind the viewer.
"""

from __future__ import annotations

from .. import gpu
from .graph import HDR_FORMAT, bind, color_target, fullscreen_pipeline
from .timing import begin_render_pass

SHADER = "render/shafts.wgsl"


class SunShaftsPass:
    def __init__(self, device, graph, samples: int = 64):
        self.device = device
        self.graph = graph
        self.module = gpu.shader_module(device, SHADER)
        self.occlusion_pipeline = fullscreen_pipeline(
            device, self.module, "fs_occlusion", [color_target(HDR_FORMAT)]
        )
        self.set_samples(samples)

    def set_samples(self, samples: int) -> None:
        """The blur's sample count (RenderParams.shaft_samples), a pipeline constant."""
        self.blur_pipeline = fullscreen_pipeline(
            self.device, self.module, "fs_blur", [color_target(HDR_FORMAT)],
            constants={"SHAFT_SAMPLES": samples}
        )
        self._generation = -1

    def _rebind(self) -> None:
        g = self.graph
        self.occlusion_group = bind(self.device, self.occlusion_pipeline, {
            0: g.uniforms, 1: g.scene_depth[1], 2: g.eye_buffer[1], 3: g.linear_sampler,
        })
        self.blur_group = bind(self.device, self.blur_pipeline, {
            0: g.uniforms, 3: g.linear_sampler, 4: g.occlusion[1],
        })

        def target(view, label):
            return {"label": label, "color_attachments": [{
                "view": view, "load_op": "clear", "store_op": "store",
                "clear_value": (0.0, 0.0, 0.0, 1.0),
            }]}

        self.occlusion_desc = target(g.occlusion[1], "shaft occlusion")
        self.blur_desc = target(g.shafts[1], "shaft blur")
        self._generation = g.generation

    def encode(self, encoder, timer=None) -> None:
        if self._generation != self.graph.generation:
            self._rebind()
        for name, desc, pipeline, group in (
            ("shaft_occlusion", self.occlusion_desc, self.occlusion_pipeline, self.occlusion_group),
            ("shaft_blur", self.blur_desc, self.blur_pipeline, self.blur_group),
        ):
            rp = begin_render_pass(encoder, timer, name, desc)
            rp.set_pipeline(pipeline)
            rp.set_bind_group(0, group)
            rp.draw(3)
            rp.end()
