"""Detail and light with form, on real renders against float64 references: the world-space
detail noise (its fBm cut, that it is one field for every sprite and follows the flow), the
fine edge the composite puts back, a particle's shadow on itself, the sky from above, the
beer-powder term, the multiple-scattering octaves' weight and the tone curve's contrast.

The renders are lavapipe's; where a reference models the shader term by term, the tolerance
covers the noise tile's 8 bits and the eye buffer's half floats.
"""

import math

import numpy as np
import pytest
from pyglm import glm

from pywgsmoke.render import ParticleSet, Renderer, RenderParams
from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.noise import NOISE_SIZE, noise_field
from pywgsmoke.render.readback import read_texture
from pywgsmoke.render.scene import Scene
from pywgsmoke.sim.world import World

SIZE = (384, 216)
H = 0.06  # the particle sets' smoothing radius, m
#: One technique at a time on a single sprite: nothing else that shapes or lights it.
BARE = RenderParams(slices=8, noise_erosion=0.0, shutter=0.0, sprite_growth=0.0, fade_in=0.0,
                    shafts="off", ambient_occlusion=False, sprite_size=4.0, sprite_alpha=0.5,
                    eye_scale=1.0, edge_detail=0.0, self_shadow=0.0, sky_from_above=False,
                    powder=0.0, scattering_octaves=1, tone_contrast=1.0, exposure=1.0,
                    lone_fade=0.0, phase_g=0.0, phase_back=0.0)
WORLD = World(box_min=(-1.0, 0.0, -1.0), box_max=(1.0, 3.0, 1.0), walls="box", spheres=())
#: Looking along -z at the particle at (0, 1, 0): the camera's right +x, up +y.
FACE_ON = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=0.0, distance=1.2)
CENTRE = (0.0, 1.0, 0.0)


def render(device, params, source, scene=None, camera=FACE_ON, size=SIZE):
    source.world = WORLD
    renderer = Renderer(device, size, scene or Scene.default(), params)
    img = renderer.render(source, camera)
    return img, read_texture(device, renderer.graph.eye_buffer.texture), renderer


def particle(device, position=CENTRE, **kw):
    return ParticleSet(device, np.array([position]), lifetime=10.0, smoothing_radius=H, **kw)


def plane_points(camera, size, z=0.0) -> np.ndarray:
    """The world point (float64, m) on the plane z = ``z`` seen at each pixel's centre."""
    width, height = size
    inv = glm.inverse(camera.view_projection(width / height))
    xs = (np.arange(width) + 0.5) / width * 2.0 - 1.0
    ys = 1.0 - (np.arange(height) + 0.5) / height * 2.0
    m = np.array(inv.to_list(), np.float64).T  # column-major to rows
    ndc = np.stack(np.broadcast_arrays(xs[None, :], ys[:, None], 0.0, 1.0), -1)
    near = ndc @ m.T
    ndc[..., 2] = 1.0
    far = ndc @ m.T
    near, far = near[..., :3] / near[..., 3:], far[..., :3] / far[..., 3:]
    t = (z - near[..., 2]) / (far[..., 2] - near[..., 2])
    return near + (far - near) * t[..., None]


def trilinear(field: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The tile sampled as the GPU's repeat, linear sampler does at mip 0: ``at`` in tiles,
    x along the texture's width (the field's last axis)."""
    n = field.shape[0]
    p = at * n - 0.5
    i0 = np.floor(p).astype(np.int64)
    f = p - i0
    out = np.zeros(at.shape[:-1])
    for corner in range(8):
        o = np.array([(corner >> k) & 1 for k in range(3)])
        w = np.prod(np.where(o == 1, f, 1.0 - f), axis=-1)
        i = (i0 + o) % n
        out += w * field[i[..., 2], i[..., 1], i[..., 0]]
    return out


def detail_reference(at, params, weight, shift0=0.0, shift1=0.0):
    """detail.wgsl's noise and keep in float64, one octave at mip 0."""
    field = np.round(noise_field() * 255.0) / 255.0  # the r8unorm tile
    tiles = 1.0 / (params.detail_size * H)
    a = trilinear(field, (at - shift0) * tiles)
    b = trilinear(field, (at - shift1) * tiles + 0.5)
    spread = 1.0 / math.sqrt(weight ** 2 + (1.0 - weight) ** 2)
    n = np.clip(0.5 + (weight * a + (1.0 - weight) * b - 0.5) * spread, 0.0, 1.0)
    e, edge = params.edge_detail, 0.2
    x = np.clip((1.0 - n - (e - edge)) / (2.0 * edge), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x) / (1.0 - e)


# --------------------------------------------------------------------------------------------
# The detail


#: One octave, its texels coarser than the eye buffer's (mip 0 everywhere on the sprite).
DETAIL = BARE.replace(edge_detail=0.5, detail_octaves=1, detail_size=12.0, detail_period=2.0)


@pytest.mark.parametrize("phase", [0.5, 0.25])
def test_the_detail_cuts_each_sprite_as_its_float64_reference(device, phase):
    per_m = SIZE[1] / (2.0 * 1.2 * math.tan(math.radians(22.5)))
    assert NOISE_SIZE / (DETAIL.detail_size * H) <= per_m  # mip 0: the reference's
    time = phase * DETAIL.detail_period
    _, plain, _ = render(device, BARE, particle(device, time=time))
    _, cut, _ = render(device, DETAIL, particle(device, time=time))
    alpha0, alpha1 = plain[..., 3].astype(np.float64), cut[..., 3].astype(np.float64)
    inside = alpha0 > 0.05
    weight = 1.0 - abs(2.0 * phase - 1.0)
    keep = detail_reference(plane_points(FACE_ON, SIZE), DETAIL, weight)
    expected = 1.0 - np.exp(np.log1p(-alpha0) * keep)
    err = np.abs(alpha1 - expected)[inside]
    assert inside.sum() > 2000
    assert err.max() < 0.03 and err.mean() < 0.004, (err.max(), err.mean())
    # It cuts: some of the sprite gone, some denser than without.
    ratio = alpha1[inside] / alpha0[inside]
    assert (ratio < 0.1).mean() > 0.2 and (ratio > 1.2).mean() > 0.2


def test_the_detail_is_one_field_that_follows_the_flow(device):
    # A particle moving at v, drawn at t and at t + dt where it has moved by v dt: the cut
    # moves with it, texel for texel. Moved by hand with no velocity, it moves through the
    # field: the cut is another one.
    params = DETAIL.replace(detail_period=100.0)  # the cycles' blend barely changes in dt
    v = np.array([0.5, 0.0, 0.0])
    pixel_m = 2.0 * 1.2 * math.tan(math.radians(22.5)) / SIZE[1]
    dt = 8 * pixel_m / v[0]  # 8 px

    def alpha(position, velocity, t):
        src = particle(device, position, velocities=[velocity], time=t)
        return render(device, params, src)[1][..., 3].astype(np.float64)

    start = np.array(CENTRE)
    a0 = alpha(start, v, 30.0)
    a1 = alpha(start + v * dt, v, 30.0 + dt)
    still = alpha(start + v * dt, np.zeros(3), 30.0)
    assert np.abs(a1[:, 8:] - a0[:, :-8]).max() < 0.02
    assert np.abs(still[:, 8:] - a0[:, :-8]).max() > 0.2
    # Two particles in one place are cut alike (one field, not a noise per particle): their
    # opacity is one's, twice the optical depth.
    two = ParticleSet(device, np.array([CENTRE, CENTRE]), lifetime=10.0, smoothing_radius=H,
                      time=30.0)
    both = render(device, params, two)[1][..., 3].astype(np.float64)
    one = alpha(start, np.zeros(3), 30.0)
    assert np.abs(both - (1.0 - (1.0 - one) ** 2)).max() < 0.01


def test_the_fine_edge_puts_the_detail_back_where_the_smoke_is_partly_clear(device):
    cloud = ParticleSet.cloud(device, 600, CENTRE, 0.25, seed=4, smoothing_radius=H)
    camera = OrbitCamera(target=CENTRE, yaw=0.0, pitch=0.0, distance=2.0)
    params = RenderParams(slices=16, shafts="off", sprite_size=2.5, eye_scale=0.5)

    def matte(**changes):
        cloud.world = WORLD
        r = Renderer(device, (320, 180), Scene.default(), params.replace(**changes))
        r.render(cloud, camera)
        return r.matte().astype(np.float64)

    fine, soft, full = matte(), matte(fine_edge=False), matte(eye_scale=1.0)

    def detail(m):  # the matte's rms about its 3 x 3 mean where it is partly clear
        pad = np.pad(m, 1, mode="edge")
        mean = sum(pad[y:y + m.shape[0], x:x + m.shape[1]] for y in range(3)
                   for x in range(3)) / 9.0
        part = (m > 0.05) & (m < 0.95)
        return float(np.sqrt(((m - mean)[part] ** 2).mean()))

    # The half-size eye buffer's edge brought up is smooth; the fine edge has the pixel-scale
    # detail a full-size eye buffer has, or more.
    assert detail(fine) > 1.5 * detail(soft) and detail(fine) > 0.8 * detail(full)
    # Clear air and the opaque core are left as they are.
    assert (fine[soft < 1e-3] < 2e-3).all()
    core = soft > 0.999
    assert core.any() and np.abs(fine[core] - soft[core]).max() < 2e-3
    # Off at eye_scale 1 (nothing to put back): the same frame either way.
    assert np.array_equal(full, matte(eye_scale=1.0, fine_edge=False))


# --------------------------------------------------------------------------------------------
# Light with form


#: No sky light and a sun from +x (the camera's right), so the sun term stands alone.
SIDE_SUN = Scene.default().replace(ambient=0.0, light_direction=(1.0, 0.0, 0.0))


def corner_coords(size, camera=FACE_ON, radius=BARE.sprite_size * H):
    """Each pixel's sprite coordinates (x right, y up, in sprite radii) on the particle at
    CENTRE, facing the camera."""
    p = plane_points(camera, size) - np.array(CENTRE)
    return p[..., 0] / radius, p[..., 1] / radius


def test_a_particle_shadows_its_own_far_side(device):
    params = BARE.replace(self_shadow=3.0)
    _, off, _ = render(device, BARE, particle(device), SIDE_SUN)
    _, on, _ = render(device, params, particle(device), SIDE_SUN)
    a = off[..., 3].astype(np.float64)
    inside = a > 0.05
    cx, cy = corner_coords(SIZE)
    r2 = np.minimum(cx * cx + cy * cy, 1.0)
    # The chord from the fragment's point on the sprite's plane to the sphere toward the sun
    # (+x), in radii; the particle's optical depth at the centre over its diameter along it.
    along = cx
    chord = -along + np.sqrt(np.maximum(along ** 2 - (cx * cx + cy * cy) + 1.0, 0.0))
    tau_centre = BARE.extinction
    density = (1.0 - r2) ** 2
    own = 3.0 * tau_centre * density * 0.5 * chord
    tint = np.asarray(BARE.extinction_tint)
    expected = np.exp(-own[..., None] * tint)
    ratio = on[..., :3].astype(np.float64) / np.maximum(off[..., :3], 1e-6)
    err = np.abs(ratio - expected)[inside]
    assert err.max() < 0.02, err.max()
    # The side toward the sun lit, the far side in the particle's own shadow (0.92 and 0.69
    # measured).
    lit, far = inside & (cx > 0.5), inside & (cx < -0.5)
    assert ratio[lit].mean() > 0.88 and ratio[far].mean() < 0.75


def test_the_sky_lights_a_sprite_from_above_and_the_ground_from_below(device):
    scene = Scene.default().replace(sun_intensity=0.0)
    params = BARE.replace(sky_from_above=True)
    _, eye_buffer, _ = render(device, params, particle(device), scene)
    a = eye_buffer[..., 3].astype(np.float64)
    inside = a > 0.05
    rgb = eye_buffer[..., :3].astype(np.float64) / np.maximum(a, 1e-6)[..., None]
    cx, cy = corner_coords(SIZE)
    up = 0.5 + 0.5 * cy  # the normal's y: the camera's up is +y
    h, z = np.asarray(scene.sky_horizon), np.asarray(scene.sky_zenith)
    ambient = (h + z) * 0.5 * scene.ambient
    bounce = np.asarray(scene.ground_color) * ambient
    sky = (h + (z - h) * up[..., None]) * (scene.ambient * up[..., None])
    expected = np.asarray(scene.smoke_color) * (sky + bounce * (1.0 - up[..., None]))
    err = np.abs(rgb - expected)[inside] / expected[inside]
    assert err.max() < 0.02, err.max()
    # Blue from above, the ground's warmer bounce below: 1.36 times as bright measured.
    top, bottom = inside & (cy > 0.5), inside & (cy < -0.5)
    assert rgb[top].mean() > 1.25 * rgb[bottom].mean()
    assert rgb[top][:, 2].mean() > 1.5 * rgb[bottom][:, 2].mean()


def test_beer_powder_darkens_smoke_just_inside_its_sunlit_side(device):
    # Seen with the sun behind the camera (away from the sun: the term in full), a particle's
    # own shadow sets the optical depth d toward the sun; powder scales the sun by
    # 1 - exp(-2 d) blended in by powder (0.5 - 0.5 cos theta).
    scene = Scene.default().replace(ambient=0.0, light_direction=(0.3, 0.0, 1.0))
    base = BARE.replace(self_shadow=3.0)
    _, off, _ = render(device, base, particle(device), scene)
    _, on, _ = render(device, base.replace(powder=0.8), particle(device), scene)
    a = off[..., 3].astype(np.float64)
    inside = a > 0.05
    cx, cy = corner_coords(SIZE)
    light = np.array(scene.light_direction)
    p = np.stack([cx, cy, np.zeros_like(cx)], -1)
    along = p @ light
    chord = -along + np.sqrt(np.maximum(along ** 2 - (cx * cx + cy * cy) + 1.0, 0.0))
    r2 = np.minimum(cx * cx + cy * cy, 1.0)
    own = 3.0 * BARE.extinction * (1.0 - r2) ** 2 * 0.5 * chord
    colour = np.asarray(scene.light_color)
    transmitted = colour * np.exp(-own[..., None] * np.asarray(BARE.extinction_tint))
    d = -np.log(np.maximum(transmitted.mean(-1) / colour.mean(), 1e-6))
    world = plane_points(FACE_ON, SIZE)
    view = world - np.asarray(FACE_ON.position)
    cos_theta = (view / np.linalg.norm(view, axis=-1, keepdims=True)) @ light
    away = 0.8 * (0.5 - 0.5 * cos_theta)
    expected = 1.0 + (1.0 - np.exp(-2.0 * d) - 1.0) * away
    ratio = on[..., :3].astype(np.float64).mean(-1) / np.maximum(off[..., :3].mean(-1), 1e-6)
    err = np.abs(ratio - expected)[inside]
    assert err.max() < 0.02, err.max()
    assert ratio[inside].min() < 0.5  # where d is small, much darker


def test_octaves_of_no_weight_are_single_scattering(device):
    cloud = ParticleSet.cloud(device, 400, CENTRE, 0.2, seed=2, smoothing_radius=H)
    params = BARE.replace(sprite_size=2.0, sprite_alpha=0.3)
    single = render(device, params, cloud)[0]
    none = render(device, params.replace(scattering_octaves=3, scattering_weight=0.0), cloud)[0]
    some = render(device, params.replace(scattering_octaves=3, scattering_weight=0.5), cloud)[0]
    assert np.abs(single.astype(int) - none.astype(int)).max() <= 1
    assert np.abs(single.astype(int) - some.astype(int)).max() > 5


def test_the_tone_contrast_darkens_the_mid_tones_and_clips_nothing(device):
    empty = ParticleSet(device, np.zeros((0, 3)), capacity=4)
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=30.0, pitch=10.0, distance=3.0)
    plain = render(device, BARE, empty, camera=camera, size=(160, 90))[0][..., :3]
    punchy = render(device, BARE.replace(tone_contrast=1.5), empty, camera=camera,
                    size=(160, 90))[0][..., :3]

    def decode(v):  # sRGB 8-bit to linear
        c = v / 255.0
        return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)

    def encode(c):
        return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055) * 255

    mapped = decode(plain.astype(np.float64))
    expected = encode(np.power(np.power(mapped, 1 / 2.2), 1.5 * 2.2))
    # Within the 8-bit rounding of the plain frame, magnified by the curve's slope.
    slope = 1.5 * np.maximum(expected, 1.0) / np.maximum(plain, 1.0)
    assert (np.abs(punchy - expected) <= 1.0 + slope).all()
    assert punchy.mean() < plain.mean() - 10
