"""The air beyond the report's model: the curl-noise turbulence (divergence-free, reproducible,
evolving, ramped at obstacles; the GPU's field against its float64 twin) and the gusts."""

import numpy as np
import pytest
import sph_reference as ref
from noise_reference import gradient_noise, turbulence, turbulence_of
from simcase import by_slot, make

from pywgsmoke import SimParams
from pywgsmoke.sim.air import air_velocity, noise_fields

SCALE = 0.25


def field(x, seeds=(7, 8), weights=(0.8, 0.6), spheres=()):
    return turbulence(x, 1.0, SCALE, seeds, weights, floor_y=0.0, spheres=spheres)


def points(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform([-1.0, 0.1, -1.0], [1.0, 2.0, 1.0], (n, 3))


def test_noise_gradient_is_the_derivative_of_its_value():
    p = points(200) / SCALE
    value, gradient = gradient_noise(p, 11)
    e = 1e-6
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = e
        fd = (gradient_noise(p + step, 11)[0] - gradient_noise(p - step, 11)[0]) / (2 * e)
        np.testing.assert_allclose(gradient[:, axis], fd, atol=1e-6)
    assert np.abs(value).max() > 0.2  # not a flat field


@pytest.mark.parametrize("spheres", [(), (((0.2, 1.0, 0.1), 0.3),)], ids=["open", "sphere"])
def test_turbulence_is_divergence_free(spheres):
    x = points(300, seed=2)
    e = 1e-5
    div = np.zeros(len(x))
    grad_norm = np.zeros(len(x))
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = e
        dv = (field(x + step, spheres=spheres) - field(x - step, spheres=spheres)) / (2 * e)
        div += dv[:, axis]
        grad_norm += (dv**2).sum(axis=1)
    scale = np.sqrt(grad_norm.mean())  # a typical velocity gradient, 1/s
    assert scale > 1.0
    # Finite differences of float64: the divergence is ~0 to 1e-8 of the gradients.
    assert np.abs(div).max() < 1e-6 * scale, np.abs(div).max() / scale


def test_turbulence_is_reproducible_and_seeded():
    x = points(100)
    np.testing.assert_array_equal(field(x), field(x))
    assert np.abs(field(x, seeds=(9, 10)) - field(x)).mean() > 0.3 * np.abs(field(x)).mean()


def test_turbulence_evolves_smoothly_in_time():
    p = SimParams(turbulence=0.5, turbulence_scale=SCALE, turbulence_period=2.0, spheres=())
    x = points(200)
    now = turbulence_of(p, x, 5.0)
    soon = turbulence_of(p, x, 5.02)
    later = turbulence_of(p, x, 9.0)  # two periods on: other fields altogether
    typical = np.abs(now).mean()
    assert 0.3 < typical / 0.5 < 3.0  # about the amplitude asked for
    assert np.abs(soon - now).mean() < 0.05 * typical
    assert np.abs(later - now).mean() > 0.5 * typical
    # The blend keeps the speed level through a change of fields (no dip mid-way).
    mid = [np.sqrt((turbulence_of(p, x, t) ** 2).sum(axis=1).mean()) for t in (4.0, 5.0, 6.0)]
    assert max(mid) / min(mid) < 1.3


def test_turbulence_slides_along_the_floor_and_spheres():
    # At an obstacle the ramp leaves only the flow along its surface: no air into it.
    sphere = ((0.0, 1.0, 0.0), 0.3)
    x = np.array([[0.3, 1e-6, -0.2], [0.0, 1.300001, 0.0], [0.300001, 1.0, 0.0],
                  [0.0, 1.0, -0.300001]])
    normals = np.array([[0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 0, -1]], np.float64)
    v = field(x, spheres=(sphere,))
    speed = np.linalg.norm(v, axis=1)
    assert speed.mean() > 0.1  # the air still moves there, along the surface
    assert (np.abs((v * normals).sum(axis=1)) < 1e-3 * speed.mean()).all()


@pytest.mark.slow
def test_gpu_turbulence_matches_its_twin(device):
    # Isolated particles at rest (farther apart than h: no SPH forces), no buoyancy: after one
    # step their velocity is dt drag times the air's.
    grid = np.stack(np.meshgrid(*[np.arange(6)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pos = (np.array([-0.45, 0.15, -0.45]) + 0.17 * grid).astype(np.float32)
    sim = make(device, buoyancy=0.0, air_drag=5.0, turbulence=0.6, turbulence_scale=0.3,
               spheres=(((0.1, 0.7, 0.0), 0.15),), seed=4)
    sim.set_particles(pos, np.zeros_like(pos), np.full(len(pos), 10.0))
    sim.time = 2.6
    dt = 0.002
    sim.step(dt=dt)
    got = by_slot(sim.read_particles())
    p = sim.params
    rho = np.full(len(pos), 0.362658)
    _, v = ref.integrate(pos, np.zeros_like(pos), rho, np.zeros_like(pos), p, dt, time=2.6)
    air = turbulence_of(p, pos, 2.6)
    assert np.abs(air).mean() > 0.2  # the field is really there
    np.testing.assert_allclose(got["velocity"], v, rtol=0, atol=1e-4 * np.abs(v).max())


@pytest.mark.slow
def test_gusts_are_smooth_bounded_and_seeded():
    p = SimParams(wind_velocity=(0.5, 0.0, 0.0), gust=0.4, gust_period=2.0, seed=3)
    t = np.linspace(0.0, 40.0, 4001)
    v = np.array([air_velocity(p, ti) for ti in t])
    assert np.abs(v[:, 1]).max() == 0  # horizontal
    assert np.abs(v[:, [0, 2]] - [0.5, 0.0]).max() <= 0.4 + 1e-12
    assert (v[:, 0] - 0.5).std() > 0.05 and v[:, 2].std() > 0.05  # gusty on both axes
    jumps = np.abs(np.diff(v, axis=0)).max()
    assert jumps < 0.4 * 2.0 * (t[1] - t[0])  # no jerks: at most ~2 amplitudes a period
    again = np.array([air_velocity(p, ti) for ti in t])
    np.testing.assert_array_equal(v, again)
    other = np.array([air_velocity(p.replace(seed=4), ti) for ti in t])
    assert np.abs(other - v).mean() > 0.02
    np.testing.assert_array_equal(air_velocity(p.replace(gust=0.0), 7.3), [0.5, 0.0, 0.0])


def test_noise_fields_blend_two_seeds():
    p = SimParams(turbulence_period=2.0)
    s0, s1, w0, w1 = noise_fields(p, 0.0)
    assert (w0, w1) == (1.0, 0.0)
    s0b, s1b, w0b, w1b = noise_fields(p, 2.0)
    assert s0b == s1 and (w0b, w1b) == (1.0, 0.0)  # the second field has become the first
    _, _, w0m, w1m = noise_fields(p, 1.0)
    np.testing.assert_allclose(w0m**2 + w1m**2, 1.0)
