"""ShadowMapPass: the opaque scene's depth from the sun, into ``graph.shadow_map``.

One ray per texel along the sun's rays (orthographic light view, see ``frame.light_matrices``);
the depth written is the light NDC depth of the nearest opaque hit, 1 where there is none.
"""

from __future__ import annotations

from .. import gpu
from .graph import DEPTH_FORMAT, bind, fullscreen_pipeline
from .timing import begin_render_pass

SHADER = "render/shadow.wgsl"


class ShadowMapPass:
    def __init__(self, device, graph, spheres: int = 0):
        self.device = device
        self.graph = graph
        self.set_spheres(spheres)
        self.desc = {
            "label": "shadow map",
            "color_attachments": [],
            "depth_stencil_attachment": {
                "view": graph.shadow_map[1],
                "depth_clear_value": 1.0,
                "depth_load_op": "clear",
                "depth_store_op": "store",
            },
        }

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count, a pipeline constant of the ray caster (trace.wgsl)."""
        module = gpu.shader_module(self.device, SHADER)
        depth = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}
        self.pipeline = fullscreen_pipeline(self.device, module, "fs_shadow", [], depth,
                                            constants={"SCENE_SPHERES": spheres}, label="shadow")
        self.bind_group = bind(self.device, self.pipeline, {0: self.graph.uniforms})

    def encode(self, encoder, timer=None) -> None:
        rp = begin_render_pass(encoder, timer, "shadow_map", self.desc)
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind_group)
        rp.draw(3)
        rp.end()
