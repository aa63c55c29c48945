"""The plain SPH path (a particle an invocation) and the lane path (groups in vec4 lanes with a
neighbour list) give the same particles: they meet each particle's neighbours in the same
order, so within float rounding."""

import numpy as np
import pytest
from simcase import block, by_slot, make

from pywgsmoke import SimParams, Simulation, gpu

FIELDS = ("position", "velocity", "density", "pressure", "force", "lifetime")


def assert_same(a: dict, b: dict, device, rtol: float = 1e-5) -> None:
    """Equal to the bit on lavapipe (its compiler rounds both paths' sums alike), within
    ``rtol`` of each field's largest magnitude elsewhere."""
    exact = gpu.device_adapter_info(device).get("adapter_type") == "CPU"
    for name in FIELDS:
        x, y = a[name], b[name]
        if exact:
            np.testing.assert_array_equal(x, y, err_msg=name)
        scale = max(np.abs(x).max(), 1e-12)
        np.testing.assert_allclose(x, y, rtol=0, atol=rtol * scale, err_msg=name)


def run_both(device, pos, vel, life, steps: int, **kw) -> tuple[list[dict], dict]:
    """Both paths' particles after ``steps`` steps, and the lane path's Counters after the
    first (which kinds of density group it used)."""
    out = []
    for path in ("plain", "lanes"):
        sim = make(device, sph_path=path, max_particles=max(len(pos), 1024), **kw)
        assert sim.sph_path == path
        sim.set_particles(pos, vel, life)
        sim.step(dt=0.002)
        first = sim.read_counters()
        for _ in range(steps - 1):
            sim.step(dt=0.002)
        out.append(by_slot(sim.read_particles()))
    return out, first


def test_a_block_and_a_dense_clump(device):
    sim = make(device)
    pos, vel, life = block(sim, 500, seed=12, speed=0.2)
    rng = np.random.default_rng(8)
    clump = np.array([0.2, 0.9, 0.1]) + (rng.random((300, 3)) - 0.5) * 0.05
    pos = np.concatenate([pos, clump]).astype(np.float32)
    vel = np.concatenate([vel, rng.standard_normal((300, 3)) * 0.1]).astype(np.float32)
    life = np.ones(len(pos), np.float32)
    (plain, lanes), counters = run_both(device, pos, vel, life, steps=20,
                                        clamp_pressure=False)
    assert len(plain["index"]) == len(pos)
    # The lane path had all its kinds of group: the clump's wide ones and overfull lists.
    assert counters["wide_groups"] > 0 and counters["dense_groups"] > counters["wide_groups"]
    assert counters["groups"] > 0 and counters["four_groups"] > 0
    assert_same(plain, lanes, device)


def test_a_dense_state_under_the_lid(device):
    # The report's closed box after smoke piled up under the lid: thousands of particles at a
    # few times rest density, in cells far fuller than the neighbour list holds.
    rng = np.random.default_rng(3)
    n = 6000
    pos = np.stack([rng.uniform(-0.55, 0.55, n), rng.uniform(1.3, 1.5, n),
                    rng.uniform(-0.55, 0.55, n)], 1).astype(np.float32)
    vel = (rng.standard_normal((n, 3)) * 0.05).astype(np.float32)
    (plain, lanes), counters = run_both(device, pos, vel, np.full(n, 5.0, np.float32),
                                        steps=10)
    assert plain["density"].mean() > 1.5 * 0.59 and counters["dense_groups"] > 100
    assert_same(plain, lanes, device)


@pytest.mark.slow
def test_the_default_scene(device):
    # Emission, deaths, obstacles and every extension of the default scene, 300 steps.
    out = []
    for path in ("plain", "lanes"):
        sim = Simulation(SimParams(max_particles=8192, sph_path=path), device=device)
        for _ in range(300):
            sim.step()
        out.append(by_slot(sim.read_particles()))
    assert len(out[0]["index"]) > 300
    np.testing.assert_array_equal(out[0]["index"], out[1]["index"])
    assert_same(*out, device, rtol=1e-4)
