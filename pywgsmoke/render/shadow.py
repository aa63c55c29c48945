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
    def __init__(self, device, graph):
        self.device = device
        self.graph = graph
        module = gpu.shader_module(device, SHADER)
        depth = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}
        self.pipeline = fullscreen_pipeline(device, module, "fs_shadow", [], depth, label="shadow")
        self.bind_group = bind(device, self.pipeline, {0: graph.uniforms})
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

    def encode(self, encoder, timer=None) -> None:
        rp = begin_render_pass(encoder, timer, "shadow_map", self.desc)
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind_group)
        rp.draw(3)
        rp.end()
