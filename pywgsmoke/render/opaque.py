"""The opaque scene seen by the eye: ground, box walls, spheres, sun disc and sky
(``render/scene.wgsl``), in two passes that cast the same rays.

:class:`SceneDepthPass` writes ``graph.scene_depth`` (eye NDC depth, 1 = sky) before the
slices, so the smoke is depth-tested against it; :class:`SceneColorPass` writes the linear HDR
colour into ``graph.scene_color`` after the slices, lit by the sun through the shadow map and
the finished light buffer (the smoke's shadow) and by the sky through the smoke volume; its
alpha is the view depth in m, for the composite's depth-aware upsampling.
"""

from __future__ import annotations

from .fullscreen import DEPTH_WRITE, RayCastPass, color_pass, depth_pass
from .graph import HDR_FORMAT, color_target

SHADER = "render/scene.wgsl"


class SceneDepthPass(RayCastPass):
    SHADER = SHADER
    FRAGMENT = "fs_depth"
    DEPTH = DEPTH_WRITE
    VARIABLES = {"fs_depth": ("frame",)}
    writes = ("scene_depth",)

    def descriptor(self) -> dict:
        return depth_pass("scene depth", self.graph.scene_depth)


class SceneColorPass(RayCastPass):
    SHADER = SHADER
    FRAGMENT = "fs_color"
    TARGETS = (color_target(HDR_FORMAT),)
    VARIABLES = {"fs_color": ("frame", "switches", "shadow_map", "shadow_sampler",
                              "light_buffer", "linear_sampler", "volume")}
    reads = ("shadow_map", "light_buffer", "volume", "fire_lights")
    writes = ("scene_color",)

    def descriptor(self) -> dict:
        return color_pass("scene colour", self.graph.scene_color)
