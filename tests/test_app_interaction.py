"""The viewer's input as geometry, without a GPU: picking a sphere through the camera, dragging
it in its plane, the speed limit, the fan, orbit / pan / zoom, and the keys that pick views."""

import math

import pytest

from pywgsmoke.app import interaction
from pywgsmoke.app.interaction import Grab, drag_mode
from pywgsmoke.render.camera import OrbitCamera

#: A view 200 x 100 px from a camera 4 m in front (+z) of the point (0, 1, 0), level with it.
SIZE = (200.0, 100.0)
TAN_HALF = math.tan(math.radians(45.0) / 2)


def camera():
    return OrbitCamera(target=(0.0, 1.0, 0.0), distance=4.0, yaw=0.0, pitch=0.0, fov=45.0)


def pixel_offset(angle_tan):
    """Pixels from the view's centre of a direction at tan(angle) off the axis (vertical
    scale; the horizontal one is the same, square pixels)."""
    return angle_tan / TAN_HALF * SIZE[1] / 2


@pytest.mark.parametrize("button,modifiers,mode", [
    (1, (), "orbit"), (1, ("Shift",), "pan"), (2, (), "pan"), (3, (), "fan"),
    (1, ("Alt",), "fan"), (1, ("Control",), "sphere"), (2, ("Control",), "pan"),
    (4, (), None), (None, (), None)])
def test_a_button_starts_its_drag(button, modifiers, mode):
    assert drag_mode(button, modifiers) == mode


def test_the_ray_through_the_view_centre_is_the_view_axis():
    cam = camera()
    origin, ray = interaction.view_ray(cam, SIZE, 100.0, 50.0)
    assert origin == pytest.approx((0.0, 1.0, 4.0), abs=1e-6)
    assert ray == pytest.approx((0.0, 0.0, -1.0), abs=1e-6)


def test_a_sphere_is_picked_through_its_centre_and_missed_beside_it():
    cam = camera()
    spheres = (((0.0, 1.0, 0.0), 0.2),)
    grab = interaction.pick_sphere(cam, SIZE, 100.0, 50.0, spheres)
    assert grab == Grab(0, pytest.approx(4.0, abs=1e-6))
    # Its silhouette: sin(a) = r / d off the axis, 6.04 px here.
    edge = pixel_offset(math.tan(math.asin(0.2 / 4.0)))
    assert 6.0 < edge < 6.1
    assert interaction.pick_sphere(cam, SIZE, 100.0 + edge - 0.3, 50.0, spheres) is not None
    assert interaction.pick_sphere(cam, SIZE, 100.0, 50.0 - edge + 0.3, spheres) is not None
    assert interaction.pick_sphere(cam, SIZE, 100.0 + edge + 0.3, 50.0, spheres) is None
    assert interaction.pick_sphere(cam, SIZE, 100.0, 50.0 + edge + 0.3, spheres) is None


def test_the_nearest_sphere_on_the_ray_is_picked_and_none_behind_the_camera():
    cam = camera()
    behind = ((0.0, 1.0, 6.0), 0.5)  # 2 m behind the camera
    far = ((0.0, 1.0, -1.0), 0.3)
    near = ((0.05, 1.0, 1.0), 0.3)
    assert interaction.pick_sphere(cam, SIZE, 100.0, 50.0, (behind, far, near)) == \
        Grab(2, pytest.approx(3.0, abs=1e-6))
    assert interaction.pick_sphere(cam, SIZE, 100.0, 50.0, (behind,)) is None
    assert interaction.pick_sphere(cam, SIZE, 100.0, 50.0, ()) is None


def test_a_drag_moves_the_point_to_where_the_ray_meets_the_drag_plane():
    cam = camera()
    # The plane 4 m along the view axis is z = 0; the pointer a quarter of the view right
    # of the centre looks at x = 0.5 tan(fov / 2) aspect 4 m.
    point = interaction.drag_point(cam, SIZE, 150.0, 50.0, 4.0)
    assert point == pytest.approx((0.5 * TAN_HALF * 2.0 * 4.0, 1.0, 0.0), abs=1e-5)
    # Up in the view is +y; a nearer plane takes the point along with it.
    point = interaction.drag_point(cam, SIZE, 100.0, 25.0, 2.0)
    assert point == pytest.approx((0.0, 1.0 + 0.5 * TAN_HALF * 2.0, 2.0), abs=1e-5)


def test_a_picked_sphere_dragged_by_its_centre_stays_under_the_pointer():
    cam = OrbitCamera(target=(0.2, 0.8, -0.1), distance=3.0, yaw=35.0, pitch=20.0)
    center = (0.3, 0.9, 0.1)
    from pywgsmoke.render.frame import world_to_pixel

    u, v, _ = world_to_pixel(cam, SIZE, center)
    grab = interaction.pick_sphere(cam, SIZE, u, v, ((center, 0.1),))
    assert grab is not None and grab.index == 0
    assert interaction.drag_point(cam, SIZE, u, v, grab.depth) == pytest.approx(center, abs=1e-4)


def test_a_dragged_sphere_is_kept_inside_the_box():
    low, high = (-1.0, 0.0, -1.0), (1.0, 3.0, 1.0)
    assert interaction.inside_box((0.5, 1.0, 0.0), 0.2, low, high) == (0.5, 1.0, 0.0)
    assert interaction.inside_box((2.0, -1.0, -0.9), 0.2, low, high) == \
        pytest.approx((0.8, 0.2, -0.8))


def test_the_speed_limit_caps_the_motion_per_second():
    here, target = (0.0, 1.0, 0.0), (1.0, 1.0, 0.0)
    center, velocity = interaction.sphere_step(here, target, 0.05, max_speed=6.0)
    assert center == pytest.approx((0.3, 1.0, 0.0))  # 6 m/s for 0.05 s of the 1 m
    assert velocity == pytest.approx((6.0, 0.0, 0.0))
    # Near enough to get there this frame: all the way, at the speed that takes it there.
    center, velocity = interaction.sphere_step(here, (0.0, 1.1, 0.0), 0.05, max_speed=6.0)
    assert center == pytest.approx((0.0, 1.1, 0.0))
    assert velocity == pytest.approx((0.0, 2.0, 0.0))
    # Frame after frame it closes in at the limit and then stops at the target.
    point, frames = here, 0
    while (step := interaction.sphere_step(point, target, 1 / 30)) is not None:
        new, velocity = step
        assert math.dist(new, point) <= interaction.MAX_SPHERE_SPEED / 30 + 1e-12
        assert math.hypot(*velocity) <= interaction.MAX_SPHERE_SPEED + 1e-9
        point, frames = new, frames + 1
    assert point == pytest.approx(target) and frames == 5  # 1 m at 6 m/s in frames of 1/30 s
    assert interaction.sphere_step(here, here, 0.05) is None
    assert interaction.sphere_step(here, target, 0.0) is None


def test_the_fan_blows_from_the_camera_along_the_pointer():
    cam = camera()
    fan = interaction.aim_fan(cam, SIZE, 100.0, 50.0)
    assert fan.position == pytest.approx((0.0, 1.0, 4.0), abs=1e-6)
    assert fan.velocity == pytest.approx((0.0, 0.0, -interaction.FAN_SPEED), abs=1e-5)
    assert fan.radius == interaction.FAN_RADIUS
    assert fan.length == pytest.approx(4.0 + interaction.FAN_REACH)
    right = interaction.aim_fan(cam, SIZE, 200.0, 50.0)
    assert right.velocity[0] > 0 and math.hypot(*right.velocity) == pytest.approx(3.0)


def test_drags_and_the_wheel_orbit_pan_and_zoom():
    cam = camera()
    interaction.orbit_drag(cam, 10.0, 20.0)
    assert (cam.yaw, cam.pitch) == pytest.approx((360.0 - 3.0, 6.0))
    cam = camera()
    # A drag of the view's height to the right moves the scene with it: the target goes a
    # distance to the left (-x, seen from +z).
    interaction.pan_drag(cam, SIZE[1], 0.0, SIZE[1])
    assert cam.target == pytest.approx((-4.0, 1.0, 0.0), abs=1e-5)
    interaction.pan_drag(cam, 0.0, 25.0, SIZE[1])
    assert cam.target == pytest.approx((-4.0, 2.0, 0.0), abs=1e-5)
    cam = camera()
    interaction.wheel_zoom(cam, 100.0)
    assert cam.distance == pytest.approx(4.0 * math.exp(0.2))
    interaction.wheel_zoom(cam, -100.0)
    assert cam.distance == pytest.approx(4.0)


def test_v_cycles_and_digits_pick_every_view_of_the_renderer():
    from pywgsmoke.app import keys
    from pywgsmoke.render.composite import VIEWS

    assert keys.VIEWS is VIEWS
    seen, view = [], VIEWS[0]
    for _ in VIEWS:
        view = keys.view_for_key("v", view)
        seen.append(view)
    assert seen == [*VIEWS[1:], VIEWS[0]]
    for i, view in enumerate(VIEWS):
        assert keys.view_for_key(str(i + 1), "final") == view
    for key in ("0", str(len(VIEWS) + 1), "x", "²"):
        assert keys.view_for_key(key, "final") is None
    row = dict(keys.HELP_ROWS)[f"v, 1-{len(VIEWS)}"]
    assert all(view.replace("_", " ") in row for view in VIEWS)
    assert f"v/1-{len(VIEWS)} view" in keys.HELP_TITLE
