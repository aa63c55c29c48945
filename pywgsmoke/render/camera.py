"""An orbit camera (pyglm): it circles a target point at a distance, yaw and pitch.

World space: metres, +Y up, right-handed. Yaw turns about +Y (0 puts the camera on the +Z side
of the target, looking toward -Z), pitch raises the camera above the target's horizontal plane.
The projection maps eye depth to WebGPU's NDC depth 0..1 (``perspectiveRH_ZO``). Matrices are
pyglm ``mat4``; ``m.to_bytes()`` is column-major, which WGSL's ``mat4x4<f32>`` expects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pyglm import glm

from ..spec import Params, param

#: Pitch is kept inside +-PITCH_LIMIT degrees so the view never looks straight up or down (the
#: look-at up vector would be parallel to the view direction there).
PITCH_LIMIT = 89.0


def _finite(*values: float) -> bool:
    return all(math.isfinite(float(v)) for v in values)


@dataclass
class OrbitCamera(Params):
    """Orbit camera. Angles in degrees, lengths in world metres. Checked when made and by
    :meth:`validate` after fields were set by hand; the interaction methods keep it valid."""

    SECTION = "camera"

    target: tuple[float, float, float] = param((0.0, 2.3, 0.0), unit="m",
                                               doc="the point the camera circles, world space")
    distance: float = param(6.5, unit="m", low=0.0, low_open=True, doc="from the target")
    yaw: float = param(30.0, unit="degrees", doc="about +y; 0 puts the camera on the +z side")
    pitch: float = param(6.0, unit="degrees", low=-PITCH_LIMIT, high=PITCH_LIMIT,
                         doc="above the target's horizontal plane")
    fov: float = param(45.0, unit="degrees", low=1.0, high=170.0,
                       doc="vertical field of view")
    near: float = param(0.05, unit="m", low=0.0, low_open=True, doc="near clip plane")
    far: float = param(60.0, unit="m", low=0.0, low_open=True, doc="far clip plane")

    def _check(self) -> None:
        if not self.near < self.far:
            raise self._bad("near", f"must be below far={self.far!r}")

    def validate(self) -> None:
        """Check the fields again (ParameterError naming the first bad one)."""
        self.__post_init__()

    # ---------------------------------------------------------------------------------------
    # Derived vectors and matrices

    @property
    def offset(self) -> glm.vec3:
        """Unit vector from the target to the camera (world)."""
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        return glm.vec3(
            math.cos(pitch) * math.sin(yaw), math.sin(pitch), math.cos(pitch) * math.cos(yaw)
        )

    @property
    def position(self) -> glm.vec3:
        """Camera position, world m."""
        return glm.vec3(*self.target) + self.offset * float(self.distance)

    @property
    def forward(self) -> glm.vec3:
        """Unit view direction (camera toward target), world."""
        return -self.offset

    def view_matrix(self) -> glm.mat4:
        """World -> eye space (right-handed, camera looks down eye -Z)."""
        return glm.lookAtRH(self.position, glm.vec3(*self.target), glm.vec3(0.0, 1.0, 0.0))

    def projection_matrix(self, aspect: float) -> glm.mat4:
        """Eye -> clip space; NDC depth 0 at ``near``, 1 at ``far`` (WebGPU convention)."""
        if not (math.isfinite(aspect) and aspect > 0):
            raise ValueError(f"aspect={aspect!r} must be a finite number > 0")
        return glm.perspectiveRH_ZO(math.radians(self.fov), aspect, self.near, self.far)

    def view_projection(self, aspect: float) -> glm.mat4:
        """World -> clip space."""
        return self.projection_matrix(aspect) * self.view_matrix()

    def ray(self, x: float, y: float, width: float, height: float) -> glm.vec3:
        """Unit direction (world) from the camera through point (x, y) of a width x height
        view (pixels, +Y down)."""
        tan_half = math.tan(math.radians(self.fov) / 2.0)
        ndc_x = 2.0 * x / width - 1.0
        ndc_y = 1.0 - 2.0 * y / height
        forward = self.forward
        right = glm.normalize(glm.cross(forward, glm.vec3(0.0, 1.0, 0.0)))
        up = glm.cross(right, forward)
        return glm.normalize(forward + right * (ndc_x * tan_half * width / height)
                             + up * (ndc_y * tan_half))

    # ---------------------------------------------------------------------------------------
    # Interaction (for the desktop window)

    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        """Turn around the target by degrees; pitch is clamped to +-PITCH_LIMIT."""
        self.yaw = (self.yaw + d_yaw) % 360.0
        self.pitch = max(-PITCH_LIMIT, min(PITCH_LIMIT, self.pitch + d_pitch))

    def zoom(self, factor: float) -> None:
        """Multiply the distance by ``factor`` (> 1 moves away), kept within near..far/2."""
        if not (math.isfinite(factor) and factor > 0):
            raise ValueError(f"zoom factor={factor!r} must be finite and > 0")
        self.distance = max(self.near * 2.0, min(self.far * 0.5, self.distance * factor))

    def pan(self, dx: float, dy: float) -> None:
        """Move the target in the view plane by (dx, dy) times the distance (screen units)."""
        if not _finite(dx, dy):
            raise ValueError(f"pan ({dx!r}, {dy!r}) must be finite")
        forward = self.forward
        right = glm.normalize(glm.cross(forward, glm.vec3(0.0, 1.0, 0.0)))
        up = glm.cross(right, forward)
        moved = glm.vec3(*self.target) + (right * dx + up * dy) * float(self.distance)
        self.target = (moved.x, moved.y, moved.z)
