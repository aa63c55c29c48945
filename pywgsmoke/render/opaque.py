"""OpaqueScenePass: ground, box walls, spheres, sun disc and sky, seen by the eye.

Two parts: :meth:`encode_depth` writes ``graph.scene_depth`` (eye NDC depth, 1 = sky) before
the slices, so the smoke is depth-tested against it; :meth:`encode_color` writes the linear HDR
colour into ``graph.scene_color`` after the slices, lit by the sun through the shadow map and
the finished light buffer (the smoke's shadow).
"""

from __future__ import annotations

from .. import gpu
from .graph import DEPTH_FORMAT, HDR_FORMAT, bind, color_target, fullscreen_pipeline
from .timing import begin_render_pass

SHADER = "render/scene.wgsl"


class OpaqueScenePass:
    def __init__(self, device, graph, spheres: int = 0):
        self.device = device
        self.graph = graph
        self.set_spheres(spheres)

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count, a pipeline constant of the ray caster (trace.wgsl)."""
        module = gpu.shader_module(self.device, SHADER)
        constants = {"SCENE_SPHERES": spheres}
        depth = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}
        self.depth_pipeline = fullscreen_pipeline(
            self.device, module, "fs_depth", [], depth, constants=constants)
        self.color_pipeline = fullscreen_pipeline(
            self.device, module, "fs_color", [color_target(HDR_FORMAT)], constants=constants)
        self.depth_group = bind(self.device, self.depth_pipeline, {0: self.graph.uniforms})
        self._generation = -1

    def _rebind(self) -> None:
        g = self.graph
        self.color_group = bind(self.device, self.color_pipeline, {
            0: g.uniforms,
            1: g.shadow_map[1],
            2: g.shadow_sampler,
            3: g.light_buffer[1],
            4: g.linear_sampler,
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
        self._generation = g.generation

    def encode_depth(self, encoder, timer=None) -> None:
        if self._generation != self.graph.generation:
            self._rebind()
        rp = begin_render_pass(encoder, timer, "scene_depth", self.depth_desc)
        rp.set_pipeline(self.depth_pipeline)
        rp.set_bind_group(0, self.depth_group)
        rp.draw(3)
        rp.end()

    def encode_color(self, encoder, timer=None) -> None:
        if self._generation != self.graph.generation:
            self._rebind()
        rp = begin_render_pass(encoder, timer, "scene_color", self.color_desc)
        rp.set_pipeline(self.color_pipeline)
        rp.set_bind_group(0, self.color_group)
        rp.draw(3)
        rp.end()
