"""Property tests on real renders (offscreen, any adapter): shadows, smoke shadows, shafts,
light on either side of the viewer, empty pools, every particle drawn, bad input.

Each comparison is between two renders that differ in one cause, at pixels located by
projecting world points, and every image is first checked not to be blank.
"""

import math

import numpy as np
import pytest
import wgpu
from pyglm import glm

from pywgsmoke.render import ParticleSet, Renderer, RenderParams
from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.frame import world_to_pixel
from pywgsmoke.render.readback import read_texture
from pywgsmoke.render.scene import Scene
from pywgsmoke.sim.world import World

SIZE = (256, 144)
HIGH_SUN = (0.6, 1.0, 0.0)  # toward +X and up: shadows fall toward -X


def luminance(img, x, y, r=1):
    """Mean of rgb (0..255) in a (2r+1)^2 window around pixel (x, y)."""
    xi, yi = int(x), int(y)
    win = img[max(yi - r, 0): yi + r + 1, max(xi - r, 0): xi + r + 1, :3]
    return float(win.mean())


def assert_sane(img):
    assert img.shape == (SIZE[1], SIZE[0], 4) and img.dtype == np.uint8
    rgb = img[..., :3].astype(float)
    assert 25.0 < rgb.mean() < 235.0, f"image mean {rgb.mean():.1f}: black or white"
    assert rgb.std() > 8.0, "image almost uniform"
    assert np.all(img[..., 3] == 255)


def empty(device, world=None):
    return ParticleSet(device, np.zeros((0, 3)), capacity=16, world=world)


#: The default box with no spheres.
BARE = World.default().replace(spheres=())


def eye_texel(renderer, x, y):
    """The eye buffer / scene depth texel (row, column) under output pixel (x, y): those are
    RenderParams.eye_scale times the output size."""
    (w, h), (ew, eh) = renderer.size, renderer.graph.eye_size
    return int(y * eh / h), int(x * ew / w)


def floor_point_in_view(renderer, camera, world):
    """Pixel of a world point on the floor, checked to show that point (scene depth)."""
    x, y, depth = world_to_pixel(camera, renderer.size, world)
    assert 2 <= x < renderer.size[0] - 2 and 2 <= y < renderer.size[1] - 2
    scene_depth = read_texture(renderer.device, renderer.graph.scene_depth.texture)[..., 0]
    assert scene_depth[eye_texel(renderer, x, y)] == pytest.approx(depth, abs=4e-3), \
        "not the floor"
    return x, y


def shadow_on_floor(center, light):
    """Where the sun's ray through ``center`` meets the floor y = 0."""
    c, l_ = np.asarray(center, float), np.asarray(light, float)
    return tuple(c - l_ * (c[1] / l_[1]))


def test_zero_particles_renders_the_scene(device):
    renderer = Renderer(device, SIZE, None, RenderParams(slices=8))
    # From the side, along the back wall: sky above it.
    camera = OrbitCamera(yaw=90.0)
    no_pool = renderer.render(ParticleSet(device, np.zeros((0, 3))), camera)  # capacity 0
    assert_sane(no_pool)
    dead = ParticleSet(device, np.random.default_rng(0).uniform(-0.3, 0.3, (64, 3)) + (0, 0.7, 0),
                       np.zeros(64))
    all_dead = renderer.render(dead, camera)
    assert np.array_equal(no_pool, all_dead)
    assert read_texture(device, renderer.graph.eye_buffer.texture)[..., 3].max() == 0.0
    # The scene is there: sky above, a floor below, spheres over it.
    top, bottom = no_pool[2, :, :3].mean(axis=0), no_pool[-3, :, :3].mean(axis=0)
    assert top[2] > top[0]  # bluish sky
    assert abs(float(top.mean()) - float(bottom.mean())) > 5


def test_sphere_casts_a_shadow_on_the_floor(device):
    center, radius = (0.0, 0.45, 0.1), 0.12
    scene = Scene.default().replace(light_direction=HIGH_SUN)
    one = BARE.replace(spheres=((center, radius),))
    camera = OrbitCamera(target=(0.0, 0.2, 0.0), pitch=55.0, yaw=0.0, distance=2.6)
    light = np.asarray(HIGH_SUN) / np.linalg.norm(HIGH_SUN)
    spot = shadow_on_floor(center, light)
    lit = (0.35, 0.0, 0.1)  # floor beside the shadow, on the sun's side
    with_sphere = Renderer(device, SIZE, scene, RenderParams(slices=4))
    img = with_sphere.render(empty(device, one), camera)
    assert_sane(img)
    x, y = floor_point_in_view(with_sphere, camera, spot)
    lx, ly = floor_point_in_view(with_sphere, camera, lit)
    without = Renderer(device, SIZE, scene, RenderParams(slices=4)).render(empty(device, BARE),
                                                                           camera)
    shadowed, open_floor = luminance(img, x, y), luminance(without, x, y)
    assert shadowed < 0.75 * open_floor, (shadowed, open_floor)
    # Away from the shadow the sphere changes nothing.
    assert luminance(img, lx, ly) == pytest.approx(luminance(without, lx, ly), abs=2.0)


@pytest.mark.slow
def test_the_spheres_are_drawn_where_the_source_has_them(device):
    # The renderer reads the source's world each frame. The sphere count is a pipeline
    # constant of the ray-cast passes: a source whose world gains a sphere must give what a
    # new Renderer draws, shadows included.
    center, radius = (0.0, 0.45, 0.1), 0.12
    scene = Scene.default().replace(light_direction=HIGH_SUN)
    one = BARE.replace(spheres=((center, radius),))
    camera = OrbitCamera(target=(0.0, 0.2, 0.0), pitch=55.0, yaw=0.0, distance=2.6)
    renderer = Renderer(device, SIZE, scene, RenderParams(slices=4))
    source = empty(device, BARE)
    before = renderer.render(source, camera)
    source.world = one
    after = renderer.render(source, camera)
    fresh = Renderer(device, SIZE, scene, RenderParams(slices=4)).render(empty(device, one),
                                                                         camera)
    assert_sane(after)
    np.testing.assert_array_equal(after, fresh)
    assert np.abs(after.astype(int) - before.astype(int)).max() > 50  # the sphere is there
    source.world = BARE
    np.testing.assert_array_equal(renderer.render(source, camera), before)


@pytest.mark.slow
def test_a_moved_sphere_is_drawn_where_the_simulation_has_it(device):
    # One world: a library user who moves a sphere sees it drawn there, with no call to the
    # renderer.
    from pywgsmoke.sim import SimParams, Simulation

    scene = Scene.default().replace(light_direction=HIGH_SUN)
    camera = OrbitCamera(target=(0.0, 0.2, 0.0), pitch=55.0, yaw=0.0, distance=2.6)
    sim = Simulation(SimParams(max_particles=256, emit_rate=0.0,
                               spheres=(((-0.5, 0.45, 0.1), 0.12),)), device)
    renderer = Renderer(device, SIZE, scene, RenderParams(slices=4))
    before = renderer.render(sim, camera)
    sim.move_sphere(0, (0.0, 0.45, 0.1))
    after = renderer.render(sim, camera)
    expected = Renderer(device, SIZE, scene, RenderParams(slices=4)).render(
        empty(device, BARE.replace(spheres=(((0.0, 0.45, 0.1), 0.12),))), camera)
    np.testing.assert_array_equal(after, expected)
    assert np.abs(after.astype(int) - before.astype(int)).max() > 50


@pytest.mark.slow
def test_set_params_in_place_draws_what_a_new_renderer_draws(device):
    source = ParticleSet.column(device, 2000, (0.0, 0.1, 0.0), 0.12, 1.0, seed=3)
    camera = OrbitCamera()
    renderer = Renderer(device, SIZE, None, RenderParams(slices=8))
    renderer.render(source, camera)
    for change in (dict(slices=16), dict(exposure=1.6), dict(shaft_samples=20),
                   dict(sprite_alpha=0.3, sprite_size=2.0, shadow_alpha=0.2)):
        params = renderer.params.replace(**change)
        assert renderer.set_params(params), change
        img = renderer.render(source, camera)
        fresh = Renderer(device, SIZE, None, params).render(source, camera)
        assert_sane(img)
        np.testing.assert_array_equal(img, fresh, err_msg=str(change))
    # A parameter that sizes a texture needs a new Renderer: nothing changes.
    before = renderer.params
    assert not renderer.set_params(before.replace(light_buffer_size=128))
    assert renderer.params == before


def test_smoke_between_sun_and_floor_darkens_the_floor(device):
    scene = Scene.default().replace(light_direction=HIGH_SUN)
    light = np.asarray(HIGH_SUN) / np.linalg.norm(HIGH_SUN)
    cloud_center = (0.05, 0.75, 0.0)
    spot = shadow_on_floor(cloud_center, light)
    camera = OrbitCamera(target=(0.0, 0.3, 0.0), pitch=50.0, yaw=0.0, distance=2.8)
    renderer = Renderer(device, SIZE, scene, RenderParams(slices=16))
    clear_sky = renderer.render(empty(device, BARE), camera)
    cloud = ParticleSet.cloud(device, 1500, cloud_center, 0.14, seed=2, world=BARE)
    smoky = renderer.render(cloud, camera)
    assert_sane(smoky)
    x, y = floor_point_in_view(renderer, camera, spot)
    # The smoke itself does not cover that pixel: the floor is darker by its shadow alone.
    eye_alpha = read_texture(device, renderer.graph.eye_buffer.texture)[..., 3]
    assert eye_alpha[eye_texel(renderer, x, y)] < 0.02
    assert eye_alpha.max() > 0.5  # and the cloud is visible elsewhere
    assert luminance(smoky, x, y) < 0.8 * luminance(clear_sky, x, y)


def test_smoke_does_not_shadow_what_lies_between_it_and_the_sun(device):
    # The light buffer's alpha (nearest smoke depth from the sun) limits the smoke's shadow to
    # surfaces farther from the sun than the smoke.
    light = np.asarray(HIGH_SUN) / np.linalg.norm(HIGH_SUN)
    cloud_center = np.array([0.0, 0.7, 0.0])
    sphere_center, radius = cloud_center + light * 0.45, 0.08
    scene = Scene.default().replace(light_direction=HIGH_SUN)
    world = BARE.replace(spheres=((tuple(sphere_center), radius),))
    camera = OrbitCamera(target=(0.0, 0.8, 0.0), pitch=10.0, yaw=0.0, distance=2.6)
    normal = np.array([0.0, 0.0, 1.0]) + light
    normal /= np.linalg.norm(normal)  # a point facing both the eye and the sun
    x, y, _ = world_to_pixel(camera, SIZE, tuple(sphere_center + radius * 0.98 * normal))
    renderer = Renderer(device, SIZE, scene, RenderParams(slices=16))
    clear = renderer.render(empty(device, world), camera)
    smoky = renderer.render(ParticleSet.cloud(device, 1500, cloud_center, 0.14, seed=2,
                                              world=world), camera)
    eye_alpha = read_texture(device, renderer.graph.eye_buffer.texture)[..., 3]
    assert eye_alpha[eye_texel(renderer, x, y)] < 0.02
    lb = read_texture(device, renderer.graph.light_buffer.texture)
    assert lb[..., :3].max() > 0.9  # the cloud does shadow (it blocks the sun somewhere)
    assert luminance(clear, x, y, 0) > 60  # a sunlit point
    assert luminance(smoky, x, y, 0) == pytest.approx(luminance(clear, x, y, 0), abs=3.0)


def _sun_camera(scene=None):
    """A camera looking toward the sun of ``scene`` (default: the default scene's), a little
    upward, with the sun in view."""
    light = np.asarray((scene or Scene.default()).validated().light_direction)
    yaw = math.degrees(math.atan2(-light[0], -light[2]))
    pitch = -max(4.0, math.degrees(math.asin(light[1])) - 12.0)
    return OrbitCamera(yaw=yaw, pitch=pitch, target=(0.0, 0.9, 0.0))


def _sunlit_camera(scene=None):
    """A camera with the sun of ``scene`` behind it."""
    light = np.asarray((scene or Scene.default()).validated().light_direction)
    yaw = math.degrees(math.atan2(light[0], light[2]))
    return OrbitCamera(yaw=yaw, pitch=15.0)


@pytest.mark.slow
def test_radial_sun_shafts_brighten_toward_the_sun(device):
    # The report's box: the camera sees the sun past it, over the open case.
    from pywgsmoke.sim.params import SimParams

    scene = Scene.default()
    world = World.of(SimParams.report_model())
    camera = _sun_camera(scene)
    light = np.asarray(scene.light_direction)
    occluder = (tuple(np.asarray(camera.position) + light * 4.0), 0.3)  # hides the sun
    hidden = world.replace(spheres=(*world.spheres, occluder))
    u, v, _ = world_to_pixel(camera, SIZE, tuple(np.asarray(camera.position) + light * 40.0))
    assert 10 < u < SIZE[0] - 10 and 10 < v < SIZE[1] - 10, "sun not in view"

    radial = RenderParams(slices=4, shafts="radial")

    def shafts(w, params=None):
        r = Renderer(device, SIZE, scene, params or radial)
        img = r.render(empty(device, w), camera)
        return img, read_texture(device, r.graph.shafts.texture)[..., :3].sum(axis=2)

    open_img, open_shafts = shafts(world)
    hidden_img, hidden_shafts = shafts(hidden)
    assert_sane(open_img)
    assert_sane(hidden_img)
    # Removing the occluder brightens the shaft image around the sun's direction...
    su, sv = int(u * open_shafts.shape[1] / SIZE[0]), int(v * open_shafts.shape[0] / SIZE[1])
    window = np.s_[max(sv - 12, 0): sv + 12, max(su - 12, 0): su + 12]
    assert open_shafts[window].mean() > 2.0 * hidden_shafts[window].mean()
    # ... and the shafts, switched on, brighten the final image there.
    no_shafts, _ = shafts(world, radial.replace(shaft_exposure=0.0))
    ring = [(u + 25 * math.cos(a), v + 25 * math.sin(a)) for a in np.linspace(0, 2 * np.pi, 8)]
    ring = [(x, y) for x, y in ring if 1 <= x < SIZE[0] - 1 and 1 <= y < SIZE[1] - 1]
    gain = [luminance(open_img, x, y) - luminance(no_shafts, x, y) for x, y in ring]
    assert min(gain) >= 0.0 and np.mean(gain) > 2.0, gain


@pytest.mark.parametrize(
    "camera, front_to_back",
    [(_sunlit_camera(), True), (_sun_camera(), False)],
    ids=["sun_behind_viewer", "sun_in_front"],
)
@pytest.mark.slow
def test_light_in_front_of_or_behind_the_camera(device, camera, front_to_back):
    renderer = Renderer(device, SIZE, None, RenderParams(slices=16))
    plume = ParticleSet.column(device, 2000, (0.0, 0.1, 0.0), 0.12, 1.0, seed=5)
    img = renderer.render(plume, camera)
    assert renderer.last_front_to_back == front_to_back
    assert_sane(img)
    bare = renderer.render(empty(device), camera)
    x, y, _ = world_to_pixel(camera, SIZE, (0.0, 0.6, 0.0))
    assert abs(luminance(img, x, y, 2) - luminance(bare, x, y, 2)) > 6.0  # the smoke shows
    eye = read_texture(device, renderer.graph.eye_buffer.texture)
    renderer.render(plume, camera)
    eye = read_texture(device, renderer.graph.eye_buffer.texture)
    lit = eye[..., :3][eye[..., 3] > 0.5]
    assert lit.size and np.isfinite(lit).all() and lit.mean() > 0.02  # smoke not black


def _cloud_eye_buffers(device, params):
    """Eye buffers of one dense cloud with the sun behind the viewer, then ahead of it."""
    camera = OrbitCamera(target=(0.0, 0.8, 0.0), pitch=5.0, distance=3.2)
    cloud = ParticleSet.cloud(device, 1500, (0.0, 0.8, 0.0), 0.25, seed=4, world=BARE)
    offset = np.asarray(camera.offset)
    out = []
    for sign in (1.0, -1.0):
        light = tuple(sign * offset * np.array([1.0, 0.0, 1.0]) + (0.0, 0.6, 0.0))
        scene = Scene.default().replace(light_direction=light)
        renderer = Renderer(device, SIZE, scene, params)
        renderer.render(cloud, camera)
        assert renderer.last_front_to_back == (sign > 0)
        out.append(read_texture(device, renderer.graph.eye_buffer.texture))
    return out


@pytest.mark.slow
def test_front_to_back_and_back_to_front_cover_alike(device):
    # Coverage (alpha) does not depend on the order; under blending (front to back) and over
    # blending (back to front) must agree on it.
    behind, ahead = _cloud_eye_buffers(device, RenderParams(slices=16, sprite_alpha=0.3))
    assert behind[..., 3].max() > 0.9
    assert np.abs(behind[..., 3] - ahead[..., 3]).max() < 0.02


@pytest.mark.slow
def test_the_smoke_is_lit_on_the_side_facing_the_sun(device):
    # Sun behind the viewer: we see the cloud's sunlit side, bright. Sun ahead: its shadowed
    # side, dark. A wrong slice order or blend mode shows the far side instead and swaps these.
    behind, ahead = _cloud_eye_buffers(device, RenderParams(slices=16, sprite_alpha=0.3))
    core = (behind[..., 3] > 0.9) & (ahead[..., 3] > 0.9)
    assert core.sum() > 50

    def colour(eye):
        return float((eye[..., :3][core] / eye[..., 3:][core]).mean())

    assert colour(behind) > 1.5 * colour(ahead), (colour(behind), colour(ahead))


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["sun_straight_ahead", "sun_straight_behind"])
def test_light_exactly_along_the_view(device, sign):
    camera = OrbitCamera(pitch=-12.0, target=(0.0, 0.9, 0.0))
    scene = Scene.default().replace(light_direction=tuple(sign * np.asarray(camera.forward)))
    renderer = Renderer(device, SIZE, scene, RenderParams(slices=8))
    img = renderer.render(ParticleSet.cloud(device, 800, (0.0, 0.8, 0.0), 0.2), camera)
    assert_sane(img)
    assert renderer.last_front_to_back == (sign < 0)


def _lattice(nx, ny, spacing, center):
    xs = (np.arange(nx) - (nx - 1) / 2) * spacing + center[0]
    ys = (np.arange(ny) - (ny - 1) / 2) * spacing + center[1]
    return np.array([(x, y, center[2]) for y in ys for x in xs])


@pytest.mark.parametrize("n, slices", [(5, 7), (13, 7), (31, 16), (31, 1), (40, 3)])
def test_every_particle_is_drawn_whatever_n_mod_slices(device, n, slices):
    camera = OrbitCamera(target=(0.0, 0.8, 0.0), yaw=0.0, pitch=0.0, distance=3.0)
    spots = _lattice(8, 6, 0.16, (0.0, 0.8, 0.0))  # 48 spots in a plane facing the camera
    rng = np.random.default_rng(n * 100 + slices)
    order = rng.permutation(len(spots))
    living = order[:n]
    # The pool holds every spot; the dead ones (lifetime 0) are scattered among the living.
    life = np.zeros(len(spots), np.float32)
    life[living] = 5.0
    source = ParticleSet(device, spots, life, lifetime=5.0, smoothing_radius=0.03, world=BARE)
    # The report's look: full opacity, no light buffer (so slicing alone cannot change a pixel).
    params = RenderParams.report_look(slices=slices, sprite_alpha=1.0, shadow_alpha=0.0)
    scene = Scene.default()
    renderer = Renderer(device, SIZE, scene, params)
    img = renderer.render(source, camera)
    assert_sane(img)
    alpha = read_texture(device, renderer.graph.eye_buffer.texture)[..., 3]
    for i in range(len(spots)):
        x, y, _ = world_to_pixel(camera, SIZE, tuple(spots[i]))
        a = alpha[eye_texel(renderer, x, y)]
        if i in set(living.tolist()):
            assert a > 0.5, f"living particle {i} not drawn (N={n}, slices={slices})"
        else:
            assert a == 0.0, f"dead slot {i} drawn"
    # Sprites do not overlap: one slice or many gives the same picture.
    one = Renderer(device, SIZE, scene, params.replace(slices=1)).render(source, camera)
    assert np.abs(one.astype(int) - img.astype(int)).max() <= 2


def test_render_into_a_target_texture_follows_its_size(device):
    import wgpu

    renderer = Renderer(device, SIZE, None, RenderParams(slices=4))
    camera = OrbitCamera()
    own = renderer.render(empty(device), camera)
    target = device.create_texture(
        size=(SIZE[0], SIZE[1], 1), format="rgba8unorm",
        usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC,
    )
    assert renderer.render(empty(device), camera, target=target.create_view()) is None
    linear_target = read_texture(device, target)
    # The shader's sRGB encoding for a plain unorm target matches the hardware's.
    assert np.abs(linear_target.astype(int) - own.astype(int)).max() <= 2
    small = device.create_texture(size=(64, 36, 1), format="bgra8unorm",
                                  usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
    renderer.render(empty(device), camera, target=small)
    assert renderer.size == (64, 36)
    renderer.resize(SIZE)
    assert_sane(renderer.render(empty(device), camera))


@pytest.mark.slow
def test_renders_on_a_webgpu_default_limits_device(default_limits_device):
    dev = default_limits_device
    renderer = Renderer(dev, SIZE, None, RenderParams(slices=8))
    img = renderer.render(ParticleSet.column(dev, 1000, (0.0, 0.1, 0.0), 0.12, 1.0), OrbitCamera())
    assert_sane(img)


# --------------------------------------------------------------------------------------------
# Bad input: clear ValueErrors, never a crash inside wgpu


@pytest.mark.parametrize("size", [(0, 10), (10, 0), (-5, 10), (100_000, 10), ("a", 2), (1.5, 2)])
def test_bad_sizes(device, size):
    with pytest.raises(ValueError, match="size"):
        Renderer(device, size, None, RenderParams(slices=4))


def test_bad_resize_and_target(device):
    renderer = Renderer(device, SIZE, None, RenderParams(slices=4))
    with pytest.raises(ValueError, match="size"):
        renderer.resize((0, 0))
    with pytest.raises(ValueError, match="target"):
        renderer.render(empty(device), OrbitCamera(), target="window")


@pytest.mark.parametrize(
    "change", [{"yaw": math.nan}, {"distance": math.inf}, {"target": (math.nan, 0.0, 0.0)}]
)
def test_nan_camera_is_a_value_error(device, change):
    renderer = Renderer(device, SIZE, None, RenderParams(slices=4))
    (name, value), = change.items()
    with pytest.raises(ValueError, match=name):
        OrbitCamera(**change)
    camera = OrbitCamera()
    setattr(camera, name, value)  # by hand, past the constructor's check: the frame checks it
    with pytest.raises(ValueError, match=name):
        renderer.render(empty(device), camera)


@pytest.mark.parametrize("light", [(math.nan, 1.0, 0.0), (0.0, 0.0, 0.0), (1.0, math.inf, 0.0)])
def test_bad_light_is_a_value_error(device, light):
    with pytest.raises(ValueError, match="light_direction"):
        Renderer(device, SIZE, Scene.default().replace(light_direction=light), RenderParams())


def test_bad_sources(device, default_limits_device):
    renderer = Renderer(device, SIZE, None, RenderParams(slices=4))
    with pytest.raises(ValueError, match="particle_buffer"):
        renderer.render(object.__new__(type("NotASource", (), {"device": device})), OrbitCamera())
    other = ParticleSet(default_limits_device, np.zeros((4, 3)))
    with pytest.raises(ValueError, match="another device"):
        renderer.render(other, OrbitCamera())


def test_light_view_basis_at_the_zenith(device):
    # A sun straight overhead: the light's look-at needs another up vector, not a NaN matrix.
    renderer = Renderer(device, SIZE, Scene.default().replace(light_direction=(0, 1, 0)),
                        RenderParams(slices=4))
    img = renderer.render(ParticleSet.cloud(device, 500, (0.0, 0.8, 0.0), 0.2), OrbitCamera())
    assert_sane(img)
    assert all(math.isfinite(v) for v in glm.vec3(renderer.frame.record["light_right"][:3]))


@pytest.mark.slow
def test_renders_a_running_simulation(device):
    # The contract with pywgsmoke.sim: device, particle_buffer, capacity, params.lifetime,
    # params.smoothing_radius and the world (the box and the spheres).
    sim_module = pytest.importorskip("pywgsmoke.sim")
    from pywgsmoke.sim.params import SimParams

    sim = sim_module.Simulation(SimParams(max_particles=4096), device)
    for _ in range(120):
        sim.step(0.01)
    renderer = Renderer(device, SIZE, Scene.default(), RenderParams(slices=16))
    img = renderer.render(sim, OrbitCamera())
    assert_sane(img)
    assert read_texture(device, renderer.graph.eye_buffer.texture)[..., 3].max() > 0.3


@pytest.mark.slow
def test_fast_encode_draws_what_the_public_api_draws(device):
    from pywgsmoke.render import fastpass

    series = tuple(wgpu.version_info[:2])
    if series not in fastpass.KNOWN_SERIES:
        # A newer wgpu-py than the fast path was checked against: the renderer records through
        # the public API (test_an_unknown_wgpu_series_records_through_the_public_api).
        pytest.skip(f"wgpu-py {wgpu.__version__}: not a series the fast path knows")
    # A known series must have the internals it was checked against.
    assert fastpass.available(), f"wgpu-py {wgpu.__version__}: internals not as expected"
    plume = ParticleSet.column(device, 2000, (0.0, 0.1, 0.0), 0.12, 1.0, seed=9)
    images = []
    for fast in (True, False):
        renderer = Renderer(device, SIZE, None, RenderParams(slices=12), fast_encode=fast)
        assert renderer.slices.fast == fast
        for camera in (_sunlit_camera(), _sun_camera()):  # both blend orders
            images.append(renderer.render(plume, camera))
        renderer.resize((128, 72))  # new views: the fast path rebuilds its descriptors
        images.append(renderer.render(plume, OrbitCamera()))
    assert_sane(images[0])
    assert_sane(images[1])
    for a, b in zip(images[:3], images[3:]):
        assert np.array_equal(a, b)


def test_an_unknown_wgpu_series_records_through_the_public_api(device, monkeypatch):
    from pywgsmoke.render import fastpass

    monkeypatch.setattr(wgpu, "version_info", (0, 99, 0))
    assert not fastpass.available()
    renderer = Renderer(device, SIZE, None, RenderParams(slices=8))
    assert not renderer.slices.fast
    plume = ParticleSet.column(device, 500, (0.0, 0.1, 0.0), 0.12, 1.0, seed=9)
    assert_sane(renderer.render(plume, _sunlit_camera()))


@pytest.mark.slow
def test_diagnostic_views(device):
    from pywgsmoke.render.composite import VIEWS

    renderer = Renderer(device, SIZE, None, RenderParams(slices=8))
    plume = ParticleSet.column(device, 1500, (0.0, 0.1, 0.0), 0.12, 1.0)
    images = {}
    for view in VIEWS:
        renderer.view = view
        images[view] = renderer.render(plume, _sun_camera())
    for view in VIEWS[1:]:
        img = images[view]
        assert img[..., :3].std() > 5, f"view {view} is blank"
        assert np.abs(img.astype(int) - images["final"].astype(int)).mean() > 5
    # Light buffer view: transmitted light, so the plume's shadow is dark on a light ground.
    lb = images["light_buffer"][..., :3].mean(axis=2)
    assert lb.min() < 40 and np.median(lb) > 180
    renderer.view = "nonsense"
    with pytest.raises(ValueError, match="view"):
        renderer.render(plume, _sun_camera())


@pytest.mark.slow
def test_no_gpu_objects_are_made_per_frame(device, monkeypatch):
    # Pipelines, bind groups, buffers, textures and samplers are made once (or on a resize or
    # a new particle buffer), never per frame: count the device's factory calls.
    import wgpu

    renderer = Renderer(device, SIZE, None, RenderParams(slices=16))
    plume = ParticleSet.column(device, 1000, (0.0, 0.1, 0.0), 0.12, 1.0)
    target = device.create_texture(size=(SIZE[0], SIZE[1], 1), format="rgba8unorm-srgb",
                                   usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
    view = target.create_view()
    for camera in (_sunlit_camera(), _sun_camera()):  # both eye pipelines warmed up
        renderer.render(plume, camera, target=view)
    made = []
    cls = type(device)
    for name in ("create_render_pipeline", "create_compute_pipeline", "create_bind_group",
                 "create_buffer", "create_texture", "create_sampler", "create_shader_module",
                 "create_buffer_with_data", "create_bind_group_layout"):
        original = getattr(cls, name)

        def counting(self, *a, _name=name, _original=original, **kw):
            made.append(_name)
            return _original(self, *a, **kw)

        monkeypatch.setattr(cls, name, counting)
    for i in range(4):
        renderer.render(plume, OrbitCamera(yaw=30.0 + 20 * i), target=view)
        renderer.render(plume, _sun_camera(), target=view)
    assert made == []

