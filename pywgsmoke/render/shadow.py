"""ShadowMapPass: the opaque scene's depth from the sun, into ``graph.shadow_map``.

One ray per texel along the sun's rays (orthographic light view, see ``frame.light_matrices``);
the depth written is the light NDC depth of the nearest opaque hit, 1 where there is none.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass
from .graph import DEPTH_FORMAT


class ShadowMapPass(FullscreenPass):
    SHADER = "render/shadow.wgsl"

    def __init__(self, device, graph, spheres: int = 0):
        super().__init__(device, graph)
        self.set_spheres(spheres)

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count, a pipeline constant of the ray caster (trace.wgsl)."""
        depth = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}
        self.shadow_pipeline = self.pipeline("fs_shadow", [], depth,
                                             constants={"SCENE_SPHERES": spheres}, label="shadow")
        self.invalidate()

    def _rebind(self) -> None:
        g = self.graph
        self.bind_group = self.bind(self.shadow_pipeline, {0: g.uniforms})
        self.desc = {
            "label": "shadow map",
            "color_attachments": [],
            "depth_stencil_attachment": {
                "view": g.shadow_map[1],
                "depth_clear_value": 1.0,
                "depth_load_op": "clear",
                "depth_store_op": "store",
            },
        }

    def encode(self, encoder, timer=None) -> None:
        self.refresh()
        self.draw(encoder, timer, "shadow_map", self.desc, self.shadow_pipeline, self.bind_group)
