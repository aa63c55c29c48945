"""ShadowMapPass: the opaque scene's depth from the sun, into ``graph.shadow_map``.

One ray per texel along the sun's rays (orthographic light view, see ``frame.light_matrices``);
the depth written is the light NDC depth of the nearest opaque hit, 1 where there is none.
The opaque scene and the sun do not move with the camera: the map is drawn again only after
:meth:`ShadowMapPass.invalidate` (a new scene or light frustum).
"""

from __future__ import annotations

from .fullscreen import DEPTH_WRITE, RayCastPass, depth_pass


class ShadowMapPass(RayCastPass):
    SHADER = "render/shadow.wgsl"
    FRAGMENT = "fs_shadow"
    DEPTH = DEPTH_WRITE
    VARIABLES = {"fs_shadow": ("frame",)}
    writes = ("shadow_map",)
    when = "the scene or the light's frustum changed"

    def set_spheres(self, spheres: int) -> None:
        super().set_spheres(spheres)
        self.valid = False

    def invalidate(self) -> None:
        """Draw the map again next frame."""
        self.valid = False

    def wanted(self, frame) -> bool:
        return not self.valid

    def descriptor(self) -> dict:
        return depth_pass("shadow map", self.graph.shadow_map)

    def encode(self, encoder, frame, timer=None) -> None:
        super().encode(encoder, frame, timer)
        self.valid = True
