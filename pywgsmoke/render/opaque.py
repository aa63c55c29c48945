"""The opaque scene seen by the eye: ground, box walls, spheres, sun disc and sky
(``render/scene.wgsl``), in two passes that cast the same rays.

:class:`SceneDepthPass` writes ``graph.scene_depth`` (eye NDC depth, 1 = sky) before the
slices, so the smoke is depth-tested against it; :class:`SceneColorPass` writes the linear HDR
colour into ``graph.scene_color`` after the slices, lit by the sun through the shadow map and
the finished light buffer (the smoke's shadow) and by the sky through the smoke volume; its
alpha is the view depth in m, for the composite's depth-aware upsampling.
"""

from __future__ import annotations

from .fullscreen import FullscreenPass, color_pass, depth_pass
from .graph import DEPTH_FORMAT, HDR_FORMAT, color_target

SHADER = "render/scene.wgsl"


class SceneDepthPass(FullscreenPass):
    SHADER = SHADER
    VARIABLES = {"fs_depth": ("frame",)}
    writes = ("scene_depth",)

    def __init__(self, device, graph, spheres: int = 0):
        super().__init__(device, graph)
        self.set_spheres(spheres)

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count, a pipeline constant of the ray caster (trace.wgsl)."""
        depth = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}
        self.depth_pipeline = self.pipeline("fs_depth", [], depth,
                                            constants={"SCENE_SPHERES": spheres})

    def bind(self, frame) -> None:
        self.group = self.bind_group(self.depth_pipeline, "fs_depth")
        self.desc = depth_pass("scene depth", self.graph.scene_depth)

    def encode(self, encoder, frame, timer=None) -> None:
        self.draw(encoder, timer, "scene_depth", self.desc, self.depth_pipeline, self.group)


class SceneColorPass(FullscreenPass):
    SHADER = SHADER
    VARIABLES = {"fs_color": ("frame", "switches", "shadow_map", "shadow_sampler",
                              "light_buffer", "linear_sampler", "volume")}
    reads = ("shadow_map", "light_buffer", "volume")
    writes = ("scene_color",)

    def __init__(self, device, graph, spheres: int = 0):
        super().__init__(device, graph)
        self.set_spheres(spheres)

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count, a pipeline constant of the ray caster (trace.wgsl)."""
        self.color_pipeline = self.pipeline("fs_color", [color_target(HDR_FORMAT)],
                                            constants={"SCENE_SPHERES": spheres})

    def bind(self, frame) -> None:
        self.group = self.bind_group(self.color_pipeline, "fs_color")
        self.desc = color_pass("scene colour", self.graph.scene_color)

    def encode(self, encoder, frame, timer=None) -> None:
        self.draw(encoder, timer, "scene_color", self.desc, self.color_pipeline, self.group)
