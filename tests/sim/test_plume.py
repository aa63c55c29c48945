"""The default scene moves like a plume (the figures of ``pywgsmoke bench plume``, on a short
run): bounded speeds, a column that widens with height, drift with the wind."""

import numpy as np
import pytest

from pywgsmoke import SimParams, Simulation
from pywgsmoke.bench.plume import measure
from pywgsmoke.sim.params import Emitter


def plume(device, seconds=4.0, **kw):
    sim = Simulation(SimParams(max_particles=12000, **kw), device=device)
    sim.advance(seconds)
    return measure(sim.read_particles(), sim.params)


@pytest.mark.slow
def test_the_default_plume(device):
    # The first seconds of `bench plume`'s figures (docs/physics.md has the full run).
    still = plume(device)
    assert still["particles"] > 4000
    assert still["speed_p95"] <= 2.0 and still["speed_max"] <= 4.0
    assert still["max_band_vertical_speed"] <= 1.5
    assert not still["stalled_bands"]
    assert all(b["mean_vertical_speed"] > 0.15 for b in still["bands"] if b["from"] >= 0.5)
    assert still["smoke_top"] > 2.5  # it keeps rising
    assert -0.6 < still["centreline_exponent"] < 0.0
    windy = plume(device, wind_velocity=(1.0, 0.0, 0.0))
    assert windy["mid_height_x"] - still["mid_height_x"] >= 0.2
    assert abs(windy["mid_height_z"] - still["mid_height_z"]) < 0.15


@pytest.mark.parametrize("source_y", [None, 0.75])
def test_measure_reads_a_known_column(source_y):
    # A cone of particles: radius 0.1 m at the source growing 0.2 m a metre, rising 0.5 m/s;
    # the source the default emitter, or one of a scene's emitters list higher up.
    class State:
        pass

    p = SimParams()
    if source_y is not None:
        p = p.replace(emitters=(Emitter(position=(0.3, source_y, 0.0), radius=0.1,
                                        velocity=(0.0, 0.8, 0.0), rate=100.0),))
    source = min(e.position[1] for e in p.emitter_list)
    rng = np.random.default_rng(1)
    n = 20000
    y = rng.uniform(source, 2.9, n)
    radius = 0.1 + 0.2 * (y - source)
    angle = rng.uniform(0, 2 * np.pi, n)
    r = radius * np.sqrt(rng.random(n))
    s = State()
    s.position = np.stack([r * np.cos(angle), y, r * np.sin(angle)], 1)
    s.velocity = np.tile([0.0, 0.5, 0.0], (n, 1))
    s.smoke = np.ones(n)
    m = measure(s, p)
    np.testing.assert_allclose(m["max_band_vertical_speed"], 0.5)
    # A disc of radius R has rms radius R / sqrt(2).
    np.testing.assert_allclose(m["half_width_growth"], 0.2 / np.sqrt(2), rtol=0.1)
    assert m["centreline_exponent"] == pytest.approx(0.0, abs=1e-6)
    assert not m["stalled_bands"] and m["share_above_high"] == 0.0
    # Morton-Taylor-Turner's centreline speed, w ~ z^(-1/3) above the source: its exponent.
    s.velocity[:, 1] = 0.5 * (y - source + 1e-3) ** (-1.0 / 3.0)
    assert measure(s, p)["centreline_exponent"] == pytest.approx(-1.0 / 3.0, abs=0.03)
    # A layer of slow smoke at 2 m: a stalled band; the invisible particles do not count.
    layer = 10000
    s.position = np.concatenate([s.position, s.position[:layer] * [1, 0, 1] + [0, 2.05, 0]])
    s.velocity = np.concatenate([s.velocity, np.tile([0.0, 0.05, 0.0], (layer, 1))])
    s.smoke = np.concatenate([s.smoke, np.ones(layer)])
    m = measure(s, p)
    assert [b["from"] for b in m["stalled_bands"]] == [2.0]
    s.smoke[n:] = 0.01
    m = measure(s, p)
    assert not m["stalled_bands"] and m["visible"] == n and m["particles"] == n + layer
