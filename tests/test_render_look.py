"""The look of the smoke, on real renders: the sprites (falloff, noise, growth, opacity),
soft particles, the phase function and ambient occlusion, one extinction, depth-aware
upsampling, exposure, in-scattering, the default shot's composition, motion and flicker,
that every technique is a switch, and the same smoke at a finer simulation resolution.

Each property is checked against a render with the technique off where that can fail, so a
test fails when the technique stops doing what it is for.
"""

import dataclasses
import math

import numpy as np
import pytest

from pywgsmoke.bench.render import TECHNIQUES
from pywgsmoke.render import ParticleSet, Renderer, RenderParams
from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.frame import world_to_pixel
from pywgsmoke.render.readback import read_texture
from pywgsmoke.render.scene import Scene
from pywgsmoke.sim.world import World

SIZE = (192, 108)
#: The sprite studies: one technique at a time, no noise, motion, dissipation or form in the
#: way.
PLAIN = RenderParams(slices=16, noise_erosion=0.0, shutter=0.0, sprite_growth=0.0,
                     fade_in=0.0, shafts="off", ambient_occlusion=False, sprite_size=1.7,
                     sprite_alpha=0.3, noise_scale=0.8, edge_detail=0.0, self_shadow=0.0,
                     sky_from_above=False, powder=0.0, tone_contrast=1.0, exposure=1.0)
#: The default scene under a fixed sun, low from the left and a little behind (the studies'
#: geometry does not follow the default's light).
OPEN_AIR = Scene.default().replace(light_direction=(-0.908, 0.342, -0.243))
#: The default box, closed, with no spheres.
OPEN_WORLD = World(box_min=(-1.0, 0.0, -1.0), box_max=(1.0, 3.0, 1.0), walls="box",
                   spheres=())


def luma(img) -> np.ndarray:
    rgb = img[..., :3].astype(np.float64)
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]


def draw(device, source, camera, scene=OPEN_AIR, params=PLAIN, size=SIZE, world=OPEN_WORLD):
    """One frame of ``source`` in ``world`` (set as the source's)."""
    source.world = world
    renderer = Renderer(device, size, scene, params)
    return renderer.render(source, camera), renderer


def eye(renderer) -> np.ndarray:
    return read_texture(renderer.device, renderer.graph.eye_buffer.texture)


def optical_depth(alpha) -> float:
    """Sum over the eye buffer of -ln(1 - alpha): the smoke's extinction seen, whatever its
    spread."""
    return float(-np.log1p(-np.clip(alpha, 0.0, 0.9999)).sum())


def one_particle(device, position=(0.0, 1.0, 0.0), **kw):
    return ParticleSet(device, np.array([position]), lifetime=10.0, **kw)


FACE_ON = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=0.0, distance=1.2)


# --------------------------------------------------------------------------------------------
# 1. Sprites


def _profile(device, params):
    """Eye alpha along the row through one particle's centre, from the centre outward."""
    params = params.replace(eye_scale=1.0, sprite_size=4.0)
    _, r = draw(device, one_particle(device), FACE_ON, params=params)
    alpha = eye(r)[..., 3]
    x, y, _ = world_to_pixel(FACE_ON, SIZE, (0.0, 1.0, 0.0))
    row = alpha[int(y), int(x):]
    return row[: np.argmax(row < 1e-4)]


def test_the_smooth_falloff_has_no_kink_at_the_rim(device):
    smooth = _profile(device, PLAIN)
    report = _profile(device, PLAIN.replace(smooth_falloff=False))
    assert len(smooth) > 20 and abs(len(smooth) - len(report)) <= 1  # the same radius
    # Slope near the rim against the steepest slope: the report's 1 - r^2 is steepest exactly
    # where it is cut off; (1 - r^2)^2 arrives at the rim flat.
    for profile, low, high in ((smooth, 0.0, 0.35), (report, 0.75, 10.0)):
        slope = -np.diff(profile)
        rim = slope[-2:].mean() / slope.max()
        assert low <= rim <= high, (rim, profile)


def test_noise_erodes_the_sprite_and_moves_with_its_particle(device):
    params = PLAIN.replace(noise_erosion=0.6, eye_scale=1.0, sprite_size=3.0)
    camera = FACE_ON
    _, r = draw(device, one_particle(device), camera, params=params)
    eroded = eye(r)[..., 3]
    _, r = draw(device, one_particle(device), camera, params=params.replace(noise_erosion=0.0))
    plain = eye(r)[..., 3]
    inside = plain > 0.02
    # The noise cuts into the sprite unevenly: the eroded opacity over the round one varies
    # from texel to texel, thinner overall.
    ratio = eroded[inside] / plain[inside]
    assert ratio.std() > 0.15 and ratio.min() < 0.2 and ratio.max() > 0.9
    assert 0.3 * plain.sum() < eroded.sum() < plain.sum()
    # The pattern belongs to the particle: moved by 2.5 px worth, the image moves with it.
    x0, _, _ = world_to_pixel(camera, SIZE, (0.0, 1.0, 0.0))
    shift = 0.02
    x1, _, _ = world_to_pixel(camera, SIZE, (shift, 1.0, 0.0))
    px = round(x1 - x0)
    assert px >= 2
    exact = shift * px / (x1 - x0)
    _, r = draw(device, one_particle(device, (exact, 1.0, 0.0)), camera, params=params)
    moved = eye(r)[..., 3]
    assert np.abs(moved[:, px:] - eroded[:, :-px]).max() < 0.05
    assert np.abs(moved - eroded).max() > 0.05


def test_sprites_grow_with_age_and_keep_their_smoke(device):
    params = PLAIN.replace(sprite_growth=1.5, sprite_alpha=0.2, eye_scale=1.0)
    young = one_particle(device, ages=[0.5], lifetimes=[9.5])
    old = one_particle(device, ages=[8.0], lifetimes=[2.0])
    _, r = draw(device, young, FACE_ON, params=params.replace(fade_start=1.0))
    a_young = eye(r)[..., 3]
    _, r = draw(device, old, FACE_ON, params=params.replace(fade_start=1.0))
    a_old = eye(r)[..., 3]
    area_young, area_old = (a_young > 1e-3).sum(), (a_old > 1e-3).sum()
    growth = (1 + 1.5 * 8.0 / 10.0) / (1 + 1.5 * 0.5 / 10.0)
    assert area_old == pytest.approx(area_young * growth ** 2, rel=0.15)
    # Spread, not multiplied: the same optical depth over the larger sprite.
    assert optical_depth(a_old) == pytest.approx(optical_depth(a_young), rel=0.1)


@pytest.mark.slow
def test_opacity_follows_the_smoke_amount_and_the_fades(device):
    def depth(params=PLAIN, **kw):
        _, r = draw(device, one_particle(device, **kw), FACE_ON, params=params)
        return optical_depth(eye(r)[..., 3])

    full = depth()
    assert full > 1.0
    assert depth(smoke=[0.5]) == pytest.approx(0.5 * full, rel=0.02)
    assert depth(smoke=[0.0]) == 0.0
    assert depth(PLAIN.replace(smoke_amount=False), smoke=[0.0]) == pytest.approx(full, rel=1e-3)
    # Fading in over 0.3 s from emission: nothing at birth, half at 0.15 s.
    fading = PLAIN.replace(fade_in=0.3)
    assert depth(fading, ages=[0.0]) == 0.0
    assert depth(fading, ages=[0.15]) == pytest.approx(0.5 * full, rel=0.02)
    assert depth(fading, ages=[0.3]) == pytest.approx(full, rel=1e-3)


def lone_factor(density, self_density, lone_fade):
    """The lone fade in float64: smoothstep of the neighbours' share of the density."""
    x = np.clip((density / self_density - 1.0) / lone_fade, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


@pytest.mark.slow
def test_a_particle_alone_fades_and_one_among_neighbours_does_not(device):
    from pywgsmoke.render.particles import ParticleSetParams

    p = ParticleSetParams()
    alone = p.particle_mass * 315.0 / (64.0 * np.pi * p.smoothing_radius ** 3)
    fade = PLAIN.lone_fade
    assert fade > 0.0

    def depth(density, params=PLAIN):
        _, r = draw(device, one_particle(device, densities=[density]), FACE_ON, params=params)
        return optical_depth(eye(r)[..., 3])

    full = depth(0.59)
    assert full > 1.0
    for share in (0.0, 0.25, 0.5, 0.75, 1.0, 1.5):
        density = alone * (1.0 + share * fade)
        expected = full * lone_factor(density, alone, fade)
        assert depth(density) == pytest.approx(expected, rel=0.02, abs=1e-3), share
    assert depth(alone) == 0.0  # a particle with no neighbours is not drawn
    assert depth(alone, PLAIN.replace(lone_fade=0.0)) == pytest.approx(full, rel=1e-3)
    # A state whose densities are not known yet (0: set from outside, not stepped): drawn.
    assert depth(0.0) == pytest.approx(full, rel=1e-3)


@pytest.mark.slow
def test_the_lone_fade_takes_particles_with_few_neighbours_and_keeps_the_plume(device):
    # The default scene after 2 s: the particles the fade takes below half opacity are those
    # with fewer neighbours within h, and most of the smoke is still drawn.
    from pywgsmoke import scenefile
    from pywgsmoke.render.renderer import _check_source
    from pywgsmoke.sim import Simulation

    config = scenefile.default()
    sim = Simulation(config.sim.replace(max_particles=6000), device=device)
    sim.advance(2.0)
    s = sim.read_particles()
    alone = _check_source(device, sim)[3]
    assert alone == pytest.approx(s.density.min(), rel=1e-4)  # the loneliest has only itself
    factor = lone_factor(s.density.astype(np.float64), alone, RenderParams().lone_fade)
    pos = s.position.astype(np.float64)
    near = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1) < sim.params.smoothing_radius ** 2
    neighbours = near.sum(1) - 1
    faded, whole = factor < 0.5, factor > 0.99
    assert faded.any() and whole.any()
    assert neighbours[faded].mean() < 0.7 * neighbours[whole].mean()
    # 0.57 measured: the open-air plume's eddies (0.65 m/s) throw a good share of its edge out
    # to fewer than a neighbour or two, and those the fade takes.
    assert factor.mean() > 0.5


@pytest.mark.slow
def test_sprites_fade_out_below_an_open_top(device):
    top = OPEN_WORLD.box_max[1]
    params = PLAIN.replace(top_fade=0.5)
    camera = OrbitCamera(target=(0.0, top - 0.3, 0.0), yaw=0.0, pitch=0.0, distance=1.5)

    def depth(world, y):
        _, r = draw(device, one_particle(device, (0.0, y, 0.0)), camera, OPEN_AIR, params,
                    world=world)
        return optical_depth(eye(r)[..., 3])

    closed, open_ = OPEN_WORLD, OPEN_WORLD.replace(walls="open-top")
    low = top - 0.6
    assert depth(open_, low) == pytest.approx(depth(closed, low), rel=1e-3)
    assert depth(open_, top - 0.25) == pytest.approx(0.5 * depth(closed, top - 0.25), rel=0.02)
    assert depth(open_, top - 0.01) < 0.03 * depth(closed, top - 0.01)


# --------------------------------------------------------------------------------------------
# 2. Soft particles


FLOOR_CLOUD = ((0.0, 0.05, 0.0), 0.3)  # centre (m), radius (m): half of it below the floor


def _floor_cloud(device, soft: bool):
    """Eye alpha of a dense cloud lying across the floor, and the eye-buffer texels where the
    floor meets the cloud's sphere in front (projected)."""
    (cx, cy, cz), radius = FLOOR_CLOUD
    cloud = ParticleSet.cloud(device, 2500, (cx, cy, cz), radius, seed=5)
    camera = OrbitCamera(target=(0.0, 0.1, 0.0), yaw=20.0, pitch=25.0, distance=1.6)
    params = PLAIN.replace(soft_particles=soft, eye_scale=1.0, sprite_alpha=0.25)
    _, r = draw(device, cloud, camera, OPEN_AIR, params)
    # The near half of the ring, where the line of contact crosses the cloud's image (at its
    # sides the contact meets the cloud's own silhouette, which is sharp by nature).
    ring = math.sqrt(radius ** 2 - cy ** 2)
    toward = math.atan2(camera.offset.z, camera.offset.x)
    contact = [world_to_pixel(camera, SIZE, (cx + ring * math.cos(t), 0.0,
                                             cz + ring * math.sin(t)))[:2]
               for t in toward + np.linspace(-0.8, 0.8, 40)]
    return eye(r)[..., 3], contact


def _steps(alpha):
    """Per texel, the largest change of alpha to its right or lower neighbour."""
    steps = np.zeros_like(alpha)
    steps[:, :-1] = np.abs(np.diff(alpha, axis=1))
    steps[:-1, :] = np.maximum(steps[:-1, :], np.abs(np.diff(alpha, axis=0)))
    return steps


def _largest_step_near(steps, pixels, reach: int = 3) -> float:
    h, w = steps.shape
    return max(float(steps[max(int(y) - reach, 0):int(y) + reach + 1,
                           max(int(x) - reach, 0):int(x) + reach + 1].max())
               for x, y in pixels if 0 <= x < w and 0 <= y < h)


@pytest.mark.slow
def test_soft_particles_show_no_step_where_a_dense_cloud_meets_the_floor(device):
    # Seen from above, the cloud's lower edge is where it meets the floor. That edge must be
    # no sharper than its free edge at the top, where nothing cuts it; a hard depth test cuts
    # every sprite there along the line where its plane meets the floor.
    ratio = {}
    for soft in (True, False):
        alpha, contact = _floor_cloud(device, soft)
        assert alpha.max() > 0.9
        steps = _steps(alpha)
        centre_row = int(np.mean([y for _, y in contact])) - 10
        free = float(steps[: centre_row - 10].max())
        ratio[soft] = _largest_step_near(steps, contact) / free
    assert ratio[False] > 1.8, ratio
    assert ratio[True] < 1.2, ratio


def test_soft_particles_show_no_ring_where_sprites_cut_a_sphere(device):
    # Sprites around a sphere: inside the sphere's disc (its depth continuous), the hard test
    # draws the circles where sprite planes cut the sphere; spherical billboards do not.
    centre, radius = (0.0, 1.0, 0.0), 0.2
    world = OPEN_WORLD.replace(spheres=((centre, radius),))
    rng = np.random.default_rng(4)
    d = rng.normal(size=(300, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    src = ParticleSet(device, np.asarray(centre) + d * radius * rng.uniform(0.9, 1.2, (300, 1)),
                      lifetime=10.0)
    camera = OrbitCamera(target=centre, yaw=0.0, pitch=0.0, distance=1.5)
    steps = {}
    for soft in (True, False):
        params = PLAIN.replace(soft_particles=soft, eye_scale=1.0, sprite_alpha=0.1)
        _, r = draw(device, src, camera, OPEN_AIR, params, world=world)
        alpha = eye(r)[..., 3]
        x, y, _ = world_to_pixel(camera, SIZE, centre)
        px = radius / (2 * 1.5 * math.tan(math.radians(22.5))) * SIZE[1]
        ys, xs = np.ogrid[:SIZE[1], :SIZE[0]]
        disc = np.hypot(xs - x, ys - y) < 0.75 * px
        step = np.zeros_like(alpha)
        step[:, :-1] = np.abs(np.diff(alpha, axis=1))
        step[:-1] = np.maximum(step[:-1], np.abs(np.diff(alpha, axis=0)))
        steps[soft] = float(step[disc].max())
    assert steps[False] > 0.04 and steps[True] < 0.4 * steps[False], steps


# --------------------------------------------------------------------------------------------
# 3. Per-pixel light, phase function, ambient occlusion


def _column(device):
    rng = np.random.default_rng(11)
    n = 2500
    r = 0.2 * np.sqrt(rng.random(n))
    a = rng.random(n) * 2 * np.pi
    pos = np.stack([r * np.cos(a), 0.5 + 1.0 * rng.random(n), r * np.sin(a)], 1)
    return ParticleSet(device, pos, lifetime=10.0)


def _edge_and_core(device, light, params):
    """Final luma at the column's core and at its edges (eye alpha about 0.5) on the
    camera's middle row, over the dark wall behind it."""
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=0.0, distance=2.6)
    scene = OPEN_AIR.replace(light_direction=light)
    world = OPEN_WORLD.replace(box_min=(-1.0, 0.0, -0.6), box_max=(1.0, 3.0, 0.6))
    img, r = draw(device, _column(device), camera, scene, params, world=world)
    alpha = eye(r)[..., 3]
    h = alpha.shape[0]
    rows = slice(int(0.4 * h), int(0.6 * h))
    lum = luma(img)[int(0.4 * SIZE[1]):int(0.6 * SIZE[1])].mean(axis=0)
    a = alpha[rows].mean(axis=0)
    xs = (np.arange(SIZE[0]) * alpha.shape[1] // SIZE[0])
    a = a[xs]
    covered = np.nonzero(a > 0.05)[0]
    core = lum[covered[len(covered) // 2 - 2: len(covered) // 2 + 3]].mean()
    edges = [i for i in range(SIZE[0]) if 0.35 < a[i] < 0.65]
    assert a.max() > 0.95 and len(edges) >= 2
    return lum[edges].mean(), core


@pytest.mark.slow
def test_a_backlit_column_glows_at_its_edge_and_a_front_lit_one_at_its_core(device):
    params = RenderParams(slices=32, noise_erosion=0.0, shutter=0.0, sprite_growth=0.0,
                          shafts="off", sprite_size=1.7, sprite_alpha=0.3)
    behind = (0.25, 0.35, -1.0)  # the sun behind the column, a little aside and above
    front = (0.25, 0.35, 1.0)  # behind the camera
    edge, core = _edge_and_core(device, behind, params)
    assert edge > core + 10.0, (edge, core)
    front_edge, front_core = _edge_and_core(device, front, params)
    assert front_core > front_edge + 10.0, (front_edge, front_core)
    # The glow is the phase function's forward lobe: scattering isotropically, the backlit
    # edge is much duller.
    edge_iso, _ = _edge_and_core(device, behind, params.replace(phase_g=0.0, phase_back=0.0))
    assert edge > edge_iso + 20.0, (edge, edge_iso)


def test_per_pixel_light_follows_the_shadow_across_a_sprite(device):
    # A large particle half in the shadow of a sphere: lit per fragment, its two halves
    # differ; lit at its centre, it is one colour.
    sun = (0.0, 1.0, 0.0)
    scene = OPEN_AIR.replace(light_direction=sun)
    world = OPEN_WORLD.replace(spheres=(((-0.15, 1.6, 0.0), 0.15),))
    params = PLAIN.replace(sprite_size=4.0, eye_scale=1.0)
    src = one_particle(device, (0.0, 1.0, 0.0))
    out = []
    for per_pixel in (True, False):
        _, r = draw(device, src, FACE_ON, scene, params.replace(per_pixel_light=per_pixel),
                    world=world)
        e = eye(r)
        x, y, _ = world_to_pixel(FACE_ON, SIZE, (0.0, 1.0, 0.0))
        d = 0.12 * SIZE[1] / (2 * 1.2 * math.tan(math.radians(22.5)))
        left, right = (e[int(y), int(x + s * d)] for s in (-1, 1))
        out.append((left[:3] / left[3]).mean() / (right[:3] / right[3]).mean())
    per_pixel, per_centre = out
    assert per_pixel < 0.6 and per_centre == pytest.approx(1.0, abs=0.02)


def test_ambient_occlusion_darkens_smoke_under_smoke(device):
    # No sun: only the sky lights the cloud. Its lower part, under the rest, gets less of it.
    scene = OPEN_AIR.replace(sun_intensity=0.0)
    cloud = ParticleSet.cloud(device, 2000, (0.0, 1.0, 0.0), 0.3, seed=2)
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=0.0, distance=2.2)
    shade = []
    for ao in (True, False):
        _, r = draw(device, cloud, camera, scene, PLAIN.replace(ambient_occlusion=ao))
        e = eye(r)
        lit = e[..., 3] > 0.5
        rows = np.nonzero(lit.any(axis=1))[0]
        top, bottom = rows[: len(rows) // 4], rows[-len(rows) // 4:]

        def colour(sel, e=e, lit=lit):
            m = np.zeros_like(lit)
            m[sel] = lit[sel]
            return float((e[..., :3][m] / e[..., 3:][m]).mean())

        shade.append(colour(bottom) / colour(top))
    with_ao, without = shade
    assert with_ao < 0.8 and without == pytest.approx(1.0, abs=0.03)


# --------------------------------------------------------------------------------------------
# 4. One extinction


def _shadow_colour(device, params, scene):
    """(b / r in the smoke's shadow on the floor, b / r of the floor in the sun)."""
    sun = (0.5, 1.0, 0.0)
    scene = scene.replace(light_direction=sun)
    cloud_at = np.array([0.0, 0.8, 0.0])
    light = np.asarray(sun) / np.linalg.norm(sun)
    spot = cloud_at - light * (cloud_at[1] / light[1])
    camera = OrbitCamera(target=(0.0, 0.3, 0.0), yaw=0.0, pitch=55.0, distance=2.6)
    # Thin enough to let some sunlight through, where a tinted extinction shows its colour.
    cloud = ParticleSet.cloud(device, 120, tuple(cloud_at), 0.2, seed=1)
    img, _ = draw(device, cloud, camera, scene, params)
    x, y, _ = world_to_pixel(camera, SIZE, tuple(spot))
    lx, ly, _ = world_to_pixel(camera, SIZE, (-0.7, 0.0, 0.4))
    shadow = img[int(y) - 1:int(y) + 2, int(x) - 1:int(x) + 2, :3].reshape(-1, 3).mean(0)
    lit = img[int(ly) - 1:int(ly) + 2, int(lx) - 1:int(lx) + 2, :3].reshape(-1, 3).mean(0)
    assert luma(shadow[None]) < 0.85 * luma(lit[None])  # it is a shadow
    return shadow[2] / shadow[0], lit[2] / lit[0]


def test_the_smokes_shadow_is_grey_blue_not_brown(device):
    shadow, lit = _shadow_colour(device, RenderParams(slices=16, shafts="off"), OPEN_AIR)
    assert shadow > lit  # the sky's light fills it in: bluer than the sunlit floor
    # The report's light opacity (blue absorbed twice as much as red) stains it brown.
    shadow, lit = _shadow_colour(device, RenderParams.report_look(slices=16, shafts="off"),
                                 Scene.report())
    assert shadow < lit


def test_one_extinction_drives_the_eyes_and_the_lights_opacity(device):
    sun = (0.0, 0.0, 1.0)  # the light buffer sees the sprite face-on, as the eye does
    scene = OPEN_AIR.replace(light_direction=sun)
    src = one_particle(device)

    def depths(params):
        """(the eye's summed optical depth, the light's optical depth per channel at the
        sprite's centre)."""
        _, r = draw(device, src, FACE_ON, scene, params)
        held = read_texture(device, r.graph.light_buffer.texture)[..., :3]  # 1 - colour x T
        transmitted = (1.0 - held) / np.asarray(scene.validated().light_color)
        light_depth = -np.log(np.clip(transmitted, 1e-4, 1.0))
        return optical_depth(eye(r)[..., 3]), light_depth.max(axis=(0, 1))

    eye1, light1 = depths(PLAIN.replace(sprite_alpha=0.2))
    eye2, light2 = depths(PLAIN.replace(sprite_alpha=1.0 - 0.8 ** 2))  # twice the extinction
    assert eye2 == pytest.approx(2.0 * eye1, rel=0.02)
    np.testing.assert_allclose(light2, 2.0 * light1, rtol=0.03)
    # The centre's optical depth for the light is the eye's (times the near-grey tint).
    tint = np.asarray(PLAIN.extinction_tint)
    np.testing.assert_allclose(light1, -math.log(0.8) * tint, rtol=0.03)
    # The report's separate light opacity no longer applies.
    _, shadow_changed = depths(PLAIN.replace(sprite_alpha=0.2, shadow_alpha=0.9,
                                           color_attenuation=(1.0, 0.1, 0.1)))
    np.testing.assert_allclose(shadow_changed, light1, rtol=1e-3)


# --------------------------------------------------------------------------------------------
# 5. Depth-aware upsampling


@pytest.mark.slow
def test_depth_aware_upsampling_keeps_a_sphere_edge_still_and_sharp(device):
    # A sphere before a smoke cloud, the camera creeping sideways a fraction of an eye-buffer
    # texel a frame: the half-size smoke upsampled must match the full-size smoke around the
    # sphere's edge in every frame (bilinear filtering smears it over the edge, and the
    # smear crawls as the texel grid moves).
    scene = OPEN_AIR
    cloud = ParticleSet.cloud(device, 2000, (0.0, 1.0, -0.1), 0.35, seed=8)
    world = OPEN_WORLD.replace(spheres=(((0.0, 1.0, 0.35), 0.18),))
    params = RenderParams(slices=16, shafts="off", shutter=0.0)
    errors = {True: [], False: []}
    for frame in range(4):
        camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.08 * frame, pitch=0.0, distance=2.4)
        full, r = draw(device, cloud, camera, scene, params.replace(eye_scale=1.0), world=world)
        depth = read_texture(device, r.graph.scene_color.texture)[..., 3]
        edge = np.zeros(depth.shape, bool)
        edge[:, 1:] |= np.abs(np.diff(depth, axis=1)) > 0.1 * depth[:, 1:]
        edge[1:, :] |= np.abs(np.diff(depth, axis=0)) > 0.1 * depth[1:, :]
        band = edge.copy()
        for _ in range(2):
            band[1:] |= band[:-1]
            band[:-1] |= band[1:]
            band[:, 1:] |= band[:, :-1]
            band[:, :-1] |= band[:, 1:]
        assert band.sum() > 100
        for aware in (True, False):
            img, _ = draw(device, cloud, camera, scene, params.replace(depth_upsample=aware),
                          world=world)
            errors[aware].append(np.abs(luma(img) - luma(full))[band].mean())
    aware, bilinear = np.array(errors[True]), np.array(errors[False])
    assert (aware < 0.6 * bilinear).all(), (aware, bilinear)
    assert aware.max() < 4.0, aware


# --------------------------------------------------------------------------------------------
# 6. Exposure, slices, light blur


@pytest.mark.slow
def test_the_light_blur_softens_the_smokes_shadow(device):
    sun = (0.4, 1.0, 0.2)
    scene = OPEN_AIR.replace(light_direction=sun)
    cloud = ParticleSet.cloud(device, 1500, (0.0, 1.0, 0.0), 0.2, seed=4)
    out = []
    for blur in (0.0, 2.0):
        _, r = draw(device, cloud, FACE_ON, scene, PLAIN.replace(light_blur=blur))
        light = read_texture(device, r.graph.light_buffer.texture)[..., 0]
        out.append((light, np.abs(np.diff(light, axis=1)).max()))
    (sharp, sharp_step), (blurred, blurred_step) = out
    assert blurred_step < 0.7 * sharp_step
    # Blurred, not thinned: the shadow's total (1 - transmitted) is about the same.
    assert blurred.sum() == pytest.approx(sharp.sum(), rel=0.1)


def test_default_render_params():
    p = RenderParams()
    assert p.slices == 64 and p.tone_map == "agx" and p.shafts == "march"
    report = RenderParams.report_look()
    assert report.slices == 32 and report.tone_map == "aces" and report.shafts == "radial"
    for name in ("smooth_falloff", "smoke_amount", "soft_particles", "per_pixel_light",
                 "ambient_occlusion", "unified_extinction", "depth_upsample"):
        assert getattr(p, name) is True and getattr(report, name) is False, name
    for name in ("noise_erosion", "sprite_growth", "fade_in", "top_fade", "lone_fade", "shutter",
                 "phase_g", "phase_back", "light_blur"):
        assert getattr(report, name) == 0.0, name
    assert report.scattering_octaves == 1


# --------------------------------------------------------------------------------------------
# The default scene: exposure, shafts, composition, flicker (one simulation for all)


@pytest.fixture(scope="module")
def default_frames(device):
    """Three consecutive 30 fps frames of the default scene after 3 s, with the renderer's
    eye buffers and in-scattering."""
    from pywgsmoke import scenefile
    from pywgsmoke.sim import Simulation

    config = scenefile.default()
    sim = Simulation(config.sim, device=device)
    sim.advance(3.0)
    renderer = Renderer(device, (256, 144), config.scene, config.render)
    frames = []
    for _ in range(3):
        img = renderer.render(sim, config.camera)
        frames.append((img, eye(renderer), read_texture(device, renderer.graph.inscatter.texture),
                       read_texture(device, renderer.graph.scene_color.texture)))
        sim.advance(1.0 / 30.0)
    return config, renderer, frames


def _smoke_mask(img, eye_buffer, threshold=0.3):
    ys = np.arange(img.shape[0]) * eye_buffer.shape[0] // img.shape[0]
    xs = np.arange(img.shape[1]) * eye_buffer.shape[1] // img.shape[1]
    return eye_buffer[..., 3][ys][:, xs] > threshold


@pytest.mark.slow
def test_the_default_frame_keeps_gradation_in_lit_smoke(default_frames):
    _, _, frames = default_frames
    img, eye_buffer, _, _ = frames[0]
    smoke = _smoke_mask(img, eye_buffer)
    assert smoke.mean() > 0.02
    lum = luma(img)[smoke]
    assert (lum >= 235).mean() <= 0.05
    # Gradation, not a flat grey: the smoke spans a range of tones.
    assert np.percentile(lum, 95) - np.percentile(lum, 5) > 40


@pytest.mark.slow
def test_the_default_shot_is_back_lit_against_a_dark_backdrop(default_frames):
    config, renderer, frames = default_frames
    scene, camera = config.scene.validated(), config.camera
    light = np.asarray(scene.light_direction)
    forward = np.asarray(camera.forward)
    angle = math.degrees(math.acos(float(light @ forward)))
    elevation = math.degrees(math.asin(light[1]))
    assert 30.0 < angle < 70.0 and 10.0 < elevation < 35.0  # three-quarter back light, low
    assert renderer.last_front_to_back is False  # the viewer faces the sun
    # The back wall's inside faces away from the sun: the backdrop is not sunlit.
    lo, hi = np.asarray(config.sim.domain_min), np.asarray(config.sim.domain_max)
    eye_pos = np.asarray(camera.position)
    assert config.sim.walls == "floor-back"  # the back wall the only one standing
    for axis in (2,):
        far = lo[axis] if eye_pos[axis] > 0 else hi[axis]
        inward = np.zeros(3)
        inward[axis] = 1.0 if far == lo[axis] else -1.0
        assert inward @ light <= 0.0
    # Back-lit: the thin smoke glows against the wall behind it, the dense core it lights
    # from behind stays darker than the thin parts (the form the light shows). At 3 s, 256 x
    # 144: the wall 1 m right of the plume 149, the thin smoke (coverage 0.5 to 0.8) 184, its
    # 90th percentile 204; the core (above 0.9) 0.73 of the thin smoke.
    coverage = renderer.matte()  # of the last of the three frames
    img = frames[2][0]
    clear = coverage < 0.02
    centre = np.asarray(world_to_pixel(camera, img.shape[1::-1], (1.0, 1.5, lo[2]))[:2])
    wall_px = (int(centre[1]), int(centre[0]))
    ys, xs = np.ogrid[: img.shape[0], : img.shape[1]]
    near_corner = (np.abs(ys - wall_px[0]) < 15) & (np.abs(xs - wall_px[1]) < 30) & clear
    assert near_corner.sum() > 20
    wall = luma(img)[near_corner].mean()
    thin = luma(img)[(coverage >= 0.5) & (coverage <= 0.8)]
    core = luma(img)[coverage > 0.9]
    assert thin.size > 100 and core.size > 100
    assert thin.mean() > wall + 20 and np.percentile(luma(img)[coverage > 0.6], 90) > wall + 45
    assert core.mean() < 0.85 * thin.mean()


def test_the_floor_is_plain_unless_tiles_are_asked_for(device):
    camera = OrbitCamera(target=(0.0, 0.0, 0.0), yaw=0.0, pitch=60.0, distance=2.0)
    empty = ParticleSet(device, np.zeros((0, 3)), capacity=4)
    plain, _ = draw(device, empty, camera, OPEN_AIR, PLAIN)
    tiled, _ = draw(device, empty, camera, OPEN_AIR.replace(ground_tiles=True), PLAIN)
    patch = np.s_[30:80, 60:130]
    assert luma(plain)[patch].std() < 2.0 < luma(tiled)[patch].std()


@pytest.mark.slow
def test_inscattering_shows_the_shadows_in_the_air(default_frames, device):
    # The default shot: beside the plume (where no smoke covers the pixel), the air in its
    # shadow scatters clearly less light than with no smoke at all.
    config, renderer, frames = default_frames
    img, eye_buffer, air, _ = frames[0]
    renderer.render(ParticleSet(device, np.zeros((0, 3)), capacity=4), config.camera)
    clear_air = read_texture(device, renderer.graph.inscatter.texture)[..., :3].mean(axis=2)
    air = air[..., :3].mean(axis=2)
    open_ = (eye_buffer[..., 3] < 0.01) & (clear_air > 0.2 * clear_air.max())
    assert open_.sum() > 100
    ratio = air[open_] / clear_air[open_]
    # 1st percentile 0.81, 5th 0.88 measured: the open-air plume, spread by its eddies, is
    # thinner than the boxed one was and shadows the air less deeply.
    assert np.percentile(ratio, 1) < 0.85 and np.median(ratio) > 0.5
    # A cloud between the sun and the air in front of the camera: the air it shadows, off the
    # cloud itself, scatters less light than with no cloud.
    sun = (0.0, 1.0, 0.0)
    scene = OPEN_AIR.replace(light_direction=sun)
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=0.0, distance=3.0)
    params = RenderParams(slices=16, haze=0.05)
    cloud = ParticleSet.cloud(device, 2000, (0.0, 2.2, 0.0), 0.25, seed=3)
    empty = ParticleSet(device, np.zeros((0, 3)), capacity=4)
    x, y, _ = world_to_pixel(camera, SIZE, (0.0, 1.0, 0.0))  # below the cloud, in its shadow
    values = []
    for src in (empty, cloud):
        img, r = draw(device, src, camera, scene, params)
        a = eye(r)
        ex, ey = int(x * a.shape[1] / SIZE[0]), int(y * a.shape[0] / SIZE[1])
        assert a[ey, ex, 3] < 0.01  # no smoke on that pixel
        values.append((read_texture(device, r.graph.inscatter.texture)[ey, ex, :3].mean(),
                       luma(img)[int(y), int(x)]))
    (air_clear, lum_clear), (air_shadow, lum_shadow) = values
    assert air_shadow < 0.8 * air_clear
    assert lum_shadow < lum_clear - 2.0


# --------------------------------------------------------------------------------------------
# 9. Motion


def _stream(device, t: float, **kw):
    """A stream of particles from a point at 15 a second, rising at 0.5 m/s and drifting in
    x, each living 1.5 s: the state at time t. Particle i keeps slot i (as in the simulation's
    pool), dead before its birth and after its death."""
    born = np.arange(0.0, 3.0, 1.0 / 15.0) + 0.011  # between frames
    age = t - born
    alive = (age >= 0.0) & (age < 1.5)
    rng = np.random.default_rng(0)
    jitter = rng.normal(0.0, 0.02, (len(born), 3))
    velocity = np.array([0.15, 0.5, 0.0])
    pos = np.array([0.0, 0.6, 0.0]) + jitter + np.maximum(age, 0.0)[:, None] * velocity
    return ParticleSet(device, pos, lifetimes=np.where(alive, 1.5 - age, 0.0), lifetime=1.5,
                       ages=np.maximum(age, 0.0), velocities=np.repeat(velocity[None], len(age), 0),
                       smoke=np.exp(-0.5 * np.maximum(age, 0.0)), **kw)


def _popping(device, params) -> float:
    """The largest jump of the stream's smoke over eight consecutive 30 fps frames, beyond a
    steady change: the second difference of the eye buffer's summed optical depth (which the
    particles' motion does not change) over its mean. A particle appearing or vanishing at
    once is a jump of its whole optical depth."""
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=0.0, distance=2.4)
    renderer = Renderer(device, SIZE, OPEN_AIR, params)
    depth = []
    for k in range(8):
        renderer.render(_stream(device, 2.0 + k / 30.0, world=OPEN_WORLD), camera)
        depth.append(optical_depth(eye(renderer)[..., 3]))
    depth = np.asarray(depth)
    return float(np.abs(np.diff(depth, 2)).max() / depth.mean())


@pytest.mark.slow
def test_no_particle_pops_in_or_out_between_frames(device):
    params = RenderParams(slices=16, shafts="off")
    smooth = _popping(device, params)
    assert smooth < 0.01, smooth
    # Born at full opacity, a particle pops in at the source; dying at the end of its life
    # without the age fade, it pops out.
    assert _popping(device, params.replace(fade_in=0.0)) > 3.0 * smooth
    assert _popping(device, params.replace(fade_start=1.0)) > 3.0 * smooth


def test_moving_sprites_stretch_along_their_motion(device):
    velocity = np.array([3.0, 0.0, 0.0])  # 10 cm across the view in 1/30 s
    src = ParticleSet(device, np.array([[0.0, 1.0, 0.0]]), lifetime=10.0,
                      velocities=velocity[None])
    out = {}
    for shutter in (0.0, 1.0 / 30.0):
        _, r = draw(device, src, FACE_ON, params=PLAIN.replace(shutter=shutter, eye_scale=1.0))
        alpha = eye(r)[..., 3]
        ys, xs = np.nonzero(alpha > 1e-3)
        out[shutter] = (np.ptp(xs) + 1, np.ptp(ys) + 1, optical_depth(alpha))
    (w0, h0, d0), (w1, h1, d1) = out[0.0], out[1.0 / 30.0]
    assert abs(w0 - h0) <= 1 and abs(h1 - h0) <= 1
    radius = PLAIN.sprite_size * 0.06
    assert w1 == pytest.approx(w0 * (1.0 + 0.1 / (2.0 * radius)), rel=0.08)
    assert d1 == pytest.approx(d0, rel=0.05)  # the same smoke, spread along its path


@pytest.mark.slow
def test_consecutive_default_frames_change_only_as_the_smoke_moves(default_frames):
    _, _, frames = default_frames
    imgs = [luma(f[0]) for f in frames]
    steady = np.abs(imgs[1] - 0.5 * (imgs[0] + imgs[2]))
    step = np.abs(imgs[2] - imgs[0])
    assert step.mean() > 0.05  # the smoke moves
    # Beyond a steady change, nothing jumps: no pixel flickers by much more than the motion.
    assert np.percentile(steady, 99.9) < 12.0 and steady.mean() < 0.5 * step.mean()


# --------------------------------------------------------------------------------------------
# 10. Every technique a switch; one sort a frame


#: bench render --techniques' switches, and the light blur (off by default: switched on).
SWITCHES = {**TECHNIQUES, "light_blur": 2.0}


@pytest.fixture(scope="module")
def switch_scene(device):
    scene = OPEN_AIR
    world = OPEN_WORLD.replace(spheres=(((0.1, 0.5, 0.1), 0.12),), walls="open-top",
                               box_max=(1.0, 1.4, 1.0))
    rng = np.random.default_rng(3)
    n = 1500
    pos = rng.normal(0.0, 0.15, (n, 3)) + (0.0, 0.55, 0.0)
    pos[:, 1] = np.abs(pos[:, 1] - 0.55) * 3 + 0.05  # reaching the floor and the top
    ages = rng.uniform(0.0, 9.0, n)
    fire = rng.uniform(0.0, 1.0, n) < 0.03  # a few glowing, for the fire's light
    src = ParticleSet(device, pos, lifetimes=10.0 - ages, ages=ages, lifetime=10.0,
                      velocities=rng.normal(0.0, 1.0, (n, 3)), smoke=rng.uniform(0.3, 1.0, n),
                      densities=rng.uniform(0.36, 0.7, n),  # some alone, some among others
                      materials=np.where(fire, 3, 0), temperatures=np.where(fire, 200.0, 0.0),
                      world=world)
    camera = OrbitCamera(target=(0.0, 0.6, 0.0), yaw=20.0, pitch=5.0, distance=2.6)
    return scene, src, camera


@pytest.mark.parametrize("name", sorted(SWITCHES))
@pytest.mark.slow
def test_every_technique_switch_changes_the_frame(device, switch_scene, name):
    scene, src, camera = switch_scene
    params = RenderParams(slices=16)
    on, _ = draw(device, src, camera, scene, params, (128, 72), src.world)
    off, _ = draw(device, src, camera, scene, params.replace(**{name: SWITCHES[name]}), (128, 72),
                  src.world)
    assert np.abs(on.astype(int) - off.astype(int)).max() >= 3, name


@pytest.mark.slow
def test_one_sort_a_frame(device, monkeypatch, switch_scene):
    from pywgsmoke.gpu.sort import BitonicSorter

    scene, src, camera = switch_scene
    renderer = Renderer(device, (64, 36), scene, RenderParams(slices=8, light_blur=1.0))
    renderer.render(src, camera)
    calls = []
    original = BitonicSorter.encode
    monkeypatch.setattr(BitonicSorter, "encode",
                        lambda self, *a, **kw: (calls.append(1), original(self, *a, **kw)))
    for _ in range(3):
        renderer.render(src, camera)
    assert len(calls) == 3


def test_the_report_look_is_the_reports_renderer(device):
    # Every technique off: the renderer draws what the report drew (its reference image, taken
    # by the report's renderer, is tests/reference/report_plume_default.png).
    params = RenderParams.report_look()
    fields = {f.name for f in dataclasses.fields(RenderParams)}
    assert set(SWITCHES) <= fields
    for name, off in SWITCHES.items():
        if name not in ("light_blur", "shafts", "tone_map"):
            assert getattr(params, name) == off, name


# --------------------------------------------------------------------------------------------
# 11. The simulation's resolution


@pytest.mark.slow
def test_a_finer_resolution_keeps_the_smokes_optical_depth_and_look(device):
    # The default scene 1.5 s in at SimParams.resolution 1 and 1.5, 128x96, the young plume in
    # view. At 1.5 there are 1.5^3 = 3.4 times the particles, their sprites 1 / 1.5 as wide
    # and (render.frame.particle_opacity) 1 / 1.5 as opaque: a line of sight meets 1.5 times
    # the sprites, and the eye's summed optical depth stays. Without the per-particle factor it
    # would be 1.36 times the first (1.5, less the saturated core near the source).
    from pywgsmoke import scenefile
    from pywgsmoke.sim import Simulation

    config = scenefile.default()
    camera = OrbitCamera(target=(0.0, 0.9, 0.0), yaw=30.0, pitch=10.0, distance=2.6)
    renderer = Renderer(device, (128, 96), config.scene, config.render)
    frames = {}
    for r in (1.0, 1.5):
        sim = Simulation(config.sim.replace(max_particles=3000, resolution=r), device=device)
        sim.advance(1.5)
        img = renderer.render(sim, camera)
        frames[r] = (sim.alive_count, img, eye(renderer))
    (n1, img1, eye1), (n2, img2, eye2) = frames[1.0], frames[1.5]
    assert n1 > 1500 and abs(n2 / n1 / 1.5**3 - 1.0) < 0.2, (n1, n2)
    # The integrated optical depth: 1.180 measured on lavapipe (1.004 with the report's
    # viscosity and eddies of half the speed and 0.7 times the size). What differs is where
    # the particles fall, how many the lone fade takes, and how the eye buffer's texels sample
    # smaller sprites.
    depth = optical_depth(eye2[..., 3]) / optical_depth(eye1[..., 3])
    assert abs(depth - 1.0) < 0.2, depth
    # The mean coverage (eye opacity over the frame): 1.085 measured (0.94 with the gentler
    # eddies and the report's viscosity). The same optical depth
    # covers a little less, as the plume's soft fringe is sprite_size h wide and h is 1 / 1.5
    # of the first (the fraction of the frame more than 5 % opaque: 0.87 of the first); the
    # simulation's finer plume is a little more compact besides (with sprites of the first's
    # world size it covers 0.93 of the first).
    coverage = eye2[..., 3].mean() / eye1[..., 3].mean()
    assert abs(coverage - 1.0) < 0.12, coverage
    # The smoke's brightness: the mean luminance of the pixels either frame has smoke in,
    # 175.1 and 174.6 (1.00) measured (171.2 and 164.5 with the gentler eddies); 0.92 of the
    # first without the per-particle factor.
    smoke = _smoke_mask(img1, eye1, 0.05) | _smoke_mask(img2, eye2, 0.05)
    assert smoke.mean() > 0.1
    bright = luma(img2)[smoke].mean() / luma(img1)[smoke].mean()
    assert abs(bright - 1.0) < 0.06, bright


def test_each_wall_is_drawn_only_where_the_scene_has_one(device):
    # The box seen from its front (outside the open front face), pitched down: the back wall's
    # middle, a side wall's, and the floor's in front of the back wall. Each face changes its
    # pixels only when the walls name it.
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=0.0, pitch=20.0, distance=4.0)
    empty = ParticleSet(device, np.zeros((0, 3)), capacity=4)
    world = OPEN_WORLD.replace(spheres=())
    frames = {walls: luma(draw(device, empty, camera, OPEN_AIR, PLAIN,
                               world=world.replace(walls=walls))[0])
              for walls in ("box", "open-top", "floor-back", "floor", "none")}
    size = frames["box"].shape[1::-1]

    def at(point):
        x, y = world_to_pixel(camera, size, point)[:2]
        return np.s_[int(y) - 2:int(y) + 3, int(x) - 2:int(x) + 3]

    def differ(a, b, where):
        return abs(frames[a][where].mean() - frames[b][where].mean()) > 3.0

    back, floor = at((0.0, 2.0, -0.99)), at((0.0, 0.0, -0.6))
    side = at((-0.99, 1.5, -0.5))
    assert differ("floor-back", "floor", back) and not differ("floor", "none", back)
    assert differ("floor", "none", floor)
    assert differ("open-top", "floor-back", side) and not differ("floor-back", "floor", side)
    assert not differ("box", "open-top", back)  # the lid is not drawn: the case is cut away


def test_the_ground_fades_into_the_sky_before_it_ends(device):
    # Far beyond the box the ground plane ends (40 m out): with the fade, the ground there is
    # the sky's colour in its direction and no second horizon shows between the horizon and
    # the near ground; without it (the report's scene) a seam runs across the frame.
    camera = OrbitCamera(target=(0.0, 1.0, 0.0), yaw=90.0, pitch=4.0, distance=6.0)
    empty = ParticleSet(device, np.zeros((0, 3)), capacity=4)
    world = OPEN_WORLD.replace(spheres=(), walls="floor")
    rows = {}
    for fade in (True, False):
        img, _ = draw(device, empty, camera, OPEN_AIR.replace(ground_fade=fade), PLAIN,
                      size=(320, 180), world=world)
        rows[fade] = np.diff(luma(img).mean(axis=1))
    horizon = int(np.argmax(np.abs(rows[True])))  # the sky's own step, in both
    assert horizon == int(np.argmax(np.abs(rows[False])))
    # Below the horizon the ground darkens steadily toward the camera (about -1.2 a row); where
    # it ends, without the fade, it is lighter than the sky beyond it: a step up (+2.1
    # measured), gone with the fade (+0.07).
    seam = {fade: float(r[horizon + 1:].max()) for fade, r in rows.items()}
    assert seam[False] > 1.5 and seam[True] < 0.5, seam


def test_the_opaque_scene_is_anti_aliased(device):
    # A sphere against the back wall, no smoke: the switch changes only the pixels on its
    # silhouette (and the scene's other edges), each to a blend of the surfaces around it; the
    # depth the smoke is tested against stays the centre's.
    camera = OrbitCamera(target=(0.0, 0.5, 0.0), yaw=0.0, pitch=0.0, distance=2.0)
    empty = ParticleSet(device, np.zeros((0, 3)), capacity=4)
    world = OPEN_WORLD.replace(spheres=(((0.0, 0.5, 0.0), 0.2),), walls="floor-back")
    frames, depths = {}, {}
    for on in (True, False):
        img, renderer = draw(device, empty, camera, OPEN_AIR, PLAIN.replace(scene_antialias=on),
                             size=(160, 90), world=world)
        frames[on] = luma(img)
        depths[on] = read_texture(device, renderer.graph.scene_depth.texture)
    np.testing.assert_array_equal(depths[True], depths[False])
    x, y = world_to_pixel(camera, (160, 90), (0.0, 0.5, 0.0))[:2]
    top = world_to_pixel(camera, (160, 90), (0.0, 0.7, 0.0))[1]
    radius = abs(y - top)  # the silhouette's radius, px (about)
    ys, xs = np.mgrid[:90, :160]
    r = np.hypot(xs + 0.5 - x, ys + 0.5 - y)
    near = r < 1.6 * radius
    changed = (np.abs(frames[True] - frames[False]) > 1.0) & near
    assert changed.sum() > 2 * radius  # a good part of the ring of 2 pi r pixels
    assert (np.abs(r[changed] - radius) < 1.5).all()  # on the silhouette only
    # Each a blend: between the darkest and lightest of the hard pixels around it.
    off = np.pad(frames[False], 1, mode="edge")
    around = np.stack([off[dy:dy + 90, dx:dx + 160] for dy in range(3) for dx in range(3)])
    v = frames[True][changed]
    assert (v >= around.min(axis=0)[changed] - 1).all()
    assert (v <= around.max(axis=0)[changed] + 1).all()
