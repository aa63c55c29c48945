"""The orbit camera: matrices, conventions (WebGPU depth 0..1, column-major bytes), interaction."""

import math

import numpy as np
import pytest
from pyglm import glm

from pywgsmoke.render.camera import PITCH_LIMIT, OrbitCamera


def test_position_is_distance_from_target_and_forward_points_at_it():
    cam = OrbitCamera(target=(0.1, 0.5, -0.2), distance=2.5, yaw=40.0, pitch=25.0)
    pos = cam.position
    assert glm.length(pos - glm.vec3(cam.target)) == pytest.approx(2.5, rel=1e-6)
    to_target = glm.normalize(glm.vec3(cam.target) - pos)
    assert glm.dot(to_target, cam.forward) == pytest.approx(1.0, abs=1e-6)
    assert pos.y > cam.target[1]  # positive pitch lifts the camera


def test_yaw_zero_puts_camera_on_plus_z():
    cam = OrbitCamera(target=(0, 0, 0), distance=3.0, yaw=0.0, pitch=0.0)
    assert tuple(cam.position) == pytest.approx((0.0, 0.0, 3.0), abs=1e-6)


def test_view_maps_target_to_negative_eye_z():
    cam = OrbitCamera(distance=2.0)
    eye = cam.view_matrix() * glm.vec4(*cam.target, 1.0)
    assert (eye.x, eye.y) == pytest.approx((0.0, 0.0), abs=1e-5)
    assert eye.z == pytest.approx(-2.0, abs=1e-5)


def test_projection_depth_is_zero_to_one():
    cam = OrbitCamera(near=0.1, far=10.0)
    proj = cam.projection_matrix(16 / 9)
    for z, want in ((-0.1, 0.0), (-10.0, 1.0)):
        clip = proj * glm.vec4(0.0, 0.0, z, 1.0)
        assert clip.z / clip.w == pytest.approx(want, abs=1e-5)


def test_to_bytes_is_column_major_as_wgsl_wants():
    m = glm.translate(glm.mat4(1.0), glm.vec3(1.0, 2.0, 3.0))
    cols = np.frombuffer(m.to_bytes(), np.float32).reshape(4, 4)
    assert tuple(cols[3, :3]) == (1.0, 2.0, 3.0)  # the translation is the 4th column


def test_orbit_clamps_pitch_and_wraps_yaw():
    cam = OrbitCamera(yaw=350.0, pitch=80.0)
    cam.orbit(20.0, 30.0)
    assert cam.yaw == pytest.approx(10.0)
    assert cam.pitch == PITCH_LIMIT
    cam.view_matrix()  # still well defined


def test_zoom_and_pan():
    cam = OrbitCamera(distance=2.0, target=(0.0, 0.0, 0.0), yaw=0.0, pitch=0.0)
    cam.zoom(0.5)
    assert cam.distance == pytest.approx(1.0)
    cam.zoom(1e9)
    assert cam.distance == pytest.approx(cam.far * 0.5)
    cam = OrbitCamera(distance=2.0, target=(0.0, 0.0, 0.0), yaw=0.0, pitch=0.0)
    cam.pan(0.1, 0.0)  # camera on +Z looking at -Z: right is +X
    assert cam.target[0] == pytest.approx(0.2) and cam.target[2] == pytest.approx(0.0, abs=1e-6)
    with pytest.raises(ValueError, match="zoom"):
        cam.zoom(0.0)


@pytest.mark.parametrize(
    "field, value",
    [("distance", math.nan), ("distance", 0.0), ("fov", 0.0), ("fov", math.inf),
     ("near", -1.0), ("yaw", math.nan), ("pitch", 95.0), ("target", (0.0, math.nan, 0.0))],
)
def test_bad_values_are_value_errors_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        OrbitCamera(**{field: value})
    cam = OrbitCamera()
    setattr(cam, field, value)  # set by hand: validate() checks again
    with pytest.raises(ValueError, match=field):
        cam.validate()
