"""OpaqueScenePass: ground, box walls, spheres, sun disc and sky, seen by the eye.

Two parts: :meth:`encode_depth` writes ``graph.scene_depth`` (eye NDC depth, 1 = sky) before
the slices, so the smoke is depth-tested against it; :meth:`encode_color` writes the linear HDR
colour into ``graph.scene_color`` after the slices, lit by the sun through the shadow map and
the finished light buffer (the smoke's shadow) and by the sky through the smoke volume; its
alpha is the view depth in m, for the composite's depth-aware upsampling.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass
from .graph import DEPTH_FORMAT, HDR_FORMAT, color_target


class OpaqueScenePass(FullscreenPass):
    SHADER = "render/scene.wgsl"

    def __init__(self, device, graph, spheres: int = 0):
        super().__init__(device, graph)
        self.set_spheres(spheres)

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count, a pipeline constant of the ray caster (trace.wgsl)."""
        constants = {"SCENE_SPHERES": spheres}
        depth = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}
        self.depth_pipeline = self.pipeline("fs_depth", [], depth, constants=constants)
        self.color_pipeline = self.pipeline("fs_color", [color_target(HDR_FORMAT)],
                                            constants=constants)
        self.invalidate()

    def _rebind(self) -> None:
        g = self.graph
        self.depth_group = self.bind(self.depth_pipeline, {0: g.uniforms})
        self.color_group = self.bind(self.color_pipeline, {
            0: g.uniforms,
            1: g.shadow_map[1],
            2: g.shadow_sampler,
            3: g.light_buffer[1],
            4: g.linear_sampler,
            5: g.volume[1],
            15: g.uniforms,
        })
        self.depth_desc = {
            "label": "scene depth",
            "color_attachments": [],
            "depth_stencil_attachment": {
                "view": g.scene_depth[1],
                "depth_clear_value": 1.0,
                "depth_load_op": "clear",
                "depth_store_op": "store",
            },
        }
        self.color_desc = {
            "label": "scene colour",
            "color_attachments": [{
                "view": g.scene_color[1], "load_op": "clear", "store_op": "store",
                "clear_value": (0.0, 0.0, 0.0, 1.0),
            }],
        }

    def encode_depth(self, encoder, timer=None) -> None:
        self.refresh()
        self.draw(encoder, timer, "scene_depth", self.depth_desc, self.depth_pipeline,
                  self.depth_group)

    def encode_color(self, encoder, timer=None) -> None:
        self.refresh()
        self.draw(encoder, timer, "scene_color", self.color_desc, self.color_pipeline,
                  self.color_group)
