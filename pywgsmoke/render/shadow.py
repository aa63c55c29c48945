"""ShadowMapPass: the opaque scene's depth from the sun, into ``graph.shadow_map``.

One ray per texel along the sun's rays (orthographic light view, see ``frame.light_matrices``);
the depth written is the light NDC depth of the nearest opaque hit, 1 where there is none.
The opaque scene and the sun do not move with the camera: the map is drawn again only after
:meth:`ShadowMapPass.invalidate` (a new scene or light frustum).
"""

from __future__ import annotations

from .fullscreen import FullscreenPass, depth_pass
from .graph import DEPTH_FORMAT


class ShadowMapPass(FullscreenPass):
    SHADER = "render/shadow.wgsl"
    VARIABLES = {"fs_shadow": ("frame",)}
    writes = ("shadow_map",)
    when = "the scene or the light's frustum changed"

    def __init__(self, device, graph, spheres: int = 0):
        super().__init__(device, graph)
        self.valid = False
        self.set_spheres(spheres)

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count, a pipeline constant of the ray caster (trace.wgsl)."""
        depth = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}
        self.shadow_pipeline = self.pipeline("fs_shadow", [], depth,
                                             constants={"SCENE_SPHERES": spheres}, label="shadow")
        self.valid = False

    def invalidate(self) -> None:
        """Draw the map again next frame."""
        self.valid = False

    def wanted(self, frame) -> bool:
        return not self.valid

    def bind(self, frame) -> None:
        self.group = self.bind_group(self.shadow_pipeline, "fs_shadow")
        self.desc = depth_pass("shadow map", self.graph.shadow_map)

    def encode(self, encoder, frame, timer=None) -> None:
        self.draw(encoder, timer, "shadow_map", self.desc, self.shadow_pipeline, self.group)
        self.valid = True
