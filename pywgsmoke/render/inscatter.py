"""InScatterPass: sunlight scattered by the air toward the eye, ray-marched at the eye
buffer's size into ``graph.inscatter`` (RenderParams.shafts = "march").

Each pixel marches its ray through a haze around the box up to the opaque scene, summing the
sunlight that the shadow map and the light buffer let through, dimmed by the smoke between
the point and the eye (the smoke volume): the shadows of the spheres and of the smoke show in
the air. The composite upsamples it with the eye buffer's depth-aware weights and adds it.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass
from .graph import HDR_FORMAT, color_target


class InScatterPass(FullscreenPass):
    SHADER = "render/inscatter.wgsl"

    def __init__(self, device, graph, steps: int = 48):
        super().__init__(device, graph)
        self.set_steps(steps)

    def set_steps(self, steps: int) -> None:
        """Steps along each ray (RenderParams.shaft_samples), a pipeline constant."""
        self.march_pipeline = self.pipeline("fs_inscatter", [color_target(HDR_FORMAT)],
                                            constants={"MARCH_STEPS": steps})
        self.invalidate()

    def _rebind(self) -> None:
        g = self.graph
        self.group = self.bind(self.march_pipeline, {
            0: g.uniforms, 1: g.scene_depth[1], 2: g.shadow_map[1], 3: g.shadow_sampler,
            4: g.light_buffer[1], 5: g.linear_sampler, 6: g.volume[1],
        })
        self.desc = {"label": "in-scattering", "color_attachments": [{
            "view": g.inscatter[1], "load_op": "clear", "store_op": "store",
            "clear_value": (0.0, 0.0, 0.0, 1.0),
        }]}

    def encode(self, encoder, timer=None) -> None:
        self.refresh()
        self.draw(encoder, timer, "inscatter", self.desc, self.march_pipeline, self.group)
