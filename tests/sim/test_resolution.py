"""SimParams.resolution: what resolving scales and what it keeps, the default per adapter, the
errors of a resolution that takes a field out of its range, the scene file's key, and a
Simulation running the resolved parameters."""

import dataclasses
import math
import tomllib

import pytest

from pywgsmoke import SimParams, Simulation, scenefile
from pywgsmoke.errors import ParameterError
from pywgsmoke.scenefile import SceneError
from pywgsmoke.sim.params import GPU_RESOLUTION, REPORT_MODEL, Emitter, is_cpu_adapter

#: What a resolution scales; every other field is kept.
SCALED = ("resolution", "smoothing_radius", "particle_mass", "max_particles", "emit_rate",
          "emit_spacing", "emitters")
GPUS = ("DiscreteGPU", "IntegratedGPU", "VirtualGPU", "Unknown", None)


def _kept(a: SimParams, b: SimParams) -> list[str]:
    """The fields outside SCALED in which ``a`` and ``b`` differ."""
    return [f.name for f in dataclasses.fields(SimParams)
            if f.name not in SCALED and getattr(a, f.name) != getattr(b, f.name)]


def test_resolving_scales_lengths_by_r_and_counts_by_r_cubed():
    source = Emitter(rate=500.0, bursts=((0.5, 1000), (1.0, 3)))
    p = SimParams(resolution=1.5, emit_spacing=0.03, emitters=(source,))
    q = p.resolved("CPU")  # an explicit resolution holds on any adapter
    r, volume = 1.5, 1.5**3
    assert q.resolution == 1.0
    assert q.smoothing_radius == 0.06 / r
    assert q.particle_mass == 5e-5 / volume
    assert q.max_particles == math.ceil(32768 * volume) == 110592
    assert q.emit_rate == 1300.0 * volume == 4387.5
    assert q.emit_spacing == 0.03 / r
    (e,) = q.emitters
    assert e.rate == 500.0 * volume == 1687.5
    assert e.bursts == ((0.5, 3375), (1.0, 10))  # round(3 r^3 = 10.125)
    assert dataclasses.replace(e, rate=source.rate, bursts=source.bursts) == source
    assert _kept(p, q) == []
    # The rest density and the particles within h stay: rho0 / m grows by r^3, h^3 shrinks.
    assert q.rest_density == p.rest_density
    assert math.isclose(q.smoothing_radius**3 / q.rest_spacing**3,
                        p.smoothing_radius**3 / p.rest_spacing**3, rel_tol=1e-12)
    assert q.cell_size == q.smoothing_radius / p.cells_per_h
    assert q.max_cells == 8 * q.max_particles


def test_a_coarser_resolution_keeps_bursts_of_one_and_no_spacing():
    q = SimParams(resolution=0.5, emitters=(Emitter(rate=80.0, bursts=((0.0, 1), (1.0, 100))),)
                  ).resolved("DiscreteGPU")
    assert q.emit_spacing is None
    assert q.max_particles == 4096 and q.smoothing_radius == 0.12
    assert q.emitters[0].rate == 10.0 and q.emitters[0].bursts == ((0.0, 1), (1.0, 12))


def test_without_a_resolution_a_cpu_adapter_runs_1_and_a_gpu_gpu_resolution():
    p = SimParams()
    assert p.resolution is None and GPU_RESOLUTION == 1.9
    assert is_cpu_adapter("CPU") and not any(is_cpu_adapter(kind) for kind in GPUS)
    assert p.resolution_for("CPU") == 1.0
    assert p.resolved("CPU") == p.replace(resolution=1.0)
    for kind in GPUS:
        assert p.resolution_for(kind) == GPU_RESOLUTION
        q = p.resolved(kind)
        assert q.smoothing_radius == 0.06 / 1.9
        assert q.max_particles == 224756  # ceil(32768 x 6.859)
        assert q.emit_rate == 1300.0 * 1.9**3
    # An explicit resolution is the scene's on every adapter.
    assert SimParams(resolution=1.0).resolved("DiscreteGPU") == SimParams(resolution=1.0)


@pytest.mark.parametrize("resolution", [None, 0.25, 1.0, 1.5, 4.0])
def test_resolving_twice_changes_nothing(resolution):
    p = SimParams(resolution=resolution, max_particles=1000)
    for kind in ("CPU", "DiscreteGPU"):
        once = p.resolved(kind)
        assert once.resolution == 1.0
        assert once.resolved(kind) is once
        assert once.resolved("IntegratedGPU" if kind == "CPU" else "CPU") is once


def test_the_report_model_keeps_its_h_on_every_adapter():
    assert REPORT_MODEL["resolution"] == 1.0
    p = SimParams.report_model()
    for kind in ("CPU", "DiscreteGPU"):
        q = p.resolved(kind)
        assert q == p
        assert (q.smoothing_radius, q.particle_mass, q.emit_rate) == (0.06, 5e-5, 240.0)
    assert SimParams.report_model(resolution=None).resolved("DiscreteGPU").smoothing_radius \
        == 0.06 / GPU_RESOLUTION


BAD = [
    (dict(resolution=0.1), "resolution=0.1: allowed range [0.25, 4]"),
    (dict(resolution=5), "resolution=5: allowed range [0.25, 4]"),
    (dict(resolution=math.nan), "resolution=nan"),
    (dict(resolution="2"), "resolution='2'"),
    (dict(resolution=True), "resolution=True"),
    (dict(max_particles=1 << 26, resolution=2.0),
     "resolution=2.0: makes max_particles=536870912 (from 67108864): allowed range "
     "[1, 67108864]"),
    (dict(emit_rate=5e6, resolution=2.0),
     "resolution=2.0: makes emit_rate=40000000.0 (from 5000000.0): allowed range [0, 10000000]"),
    (dict(emitters=(Emitter(rate=1e6),), resolution=4.0),
     "resolution=4.0: makes emitters[0].rate=64000000.0 (from 1000000.0): allowed range"),
    (dict(emitters=(Emitter(bursts=((1.0, 1 << 24),)),), resolution=4.0),
     "resolution=4.0: makes emitters[0].bursts=((1.0, 1073741824),) (from ((1.0, 16777216),)): "
     "bursts[0].count=1073741824: must be an integer in [1, 67108864]"),
    # h / r through the rule that relates fields: the release region in finest cells.
    (dict(smoothing_radius=0.001, release_distance=300.0, emit_rate=0.0, resolution=2.0),
     "resolution=2.0: makes smoothing_radius=0.0005 (from 0.001): the release region is"),
]


@pytest.mark.parametrize("fields,message", BAD, ids=[str(b[0])[:60] for b in BAD])
def test_a_resolution_out_of_range_is_named(fields, message):
    with pytest.raises(ParameterError) as exc:
        SimParams(**fields)
    text = str(exc.value)
    assert text.startswith(message) and "\n" not in text, text
    assert exc.value.field == "resolution"


def test_the_gpu_default_is_checked_where_it_is_resolved():
    p = SimParams(max_particles=20_000_000)  # fine as written and on a CPU adapter
    assert p.resolved("CPU").max_particles == 20_000_000
    with pytest.raises(ParameterError, match=r"^resolution=None: the default on a GPU adapter, "
                       r"1.9, makes max_particles=137180000 \(from 20000000\): allowed range"):
        p.resolved("DiscreteGPU")


def test_the_scene_file_key():
    dumped = scenefile.dump()
    assert "\n# resolution = (default)  # [dimensionless] r: h / r" in dumped
    config = scenefile.parse(tomllib.loads("[simulation]\nresolution = 1.5\n"), "s.toml")
    assert config.sim.resolution == 1.5
    assert config.sim == scenefile.default().sim.replace(resolution=1.5)
    again = scenefile.parse(tomllib.loads(scenefile.dump(config)), "s.toml")
    assert again.sim == config.sim
    assert "\nresolution = 1.5  # [dimensionless]" in scenefile.dump(config)
    with pytest.raises(SceneError, match=r"^s.toml: simulation.resolution = 4.0: makes "
                       r"max_particles=128000000 \(from 2000000\): allowed range \[1, 67108864\] "
                       r"\[dimensionless\]$"):
        scenefile.parse(tomllib.loads("[simulation]\nresolution = 4.0\n"
                                      "max_particles = 2000000\n"), "s.toml")
    with pytest.raises(SceneError, match=r"simulation.resolution = 0.0: allowed range"):
        scenefile.parse(tomllib.loads("[simulation]\nresolution = 0.0\n"), "s.toml")


# --------------------------------------------------------------------------------------------
# A Simulation runs the resolved parameters

#: The default scene with a small pool: 0.5 s of its stream is 650 particles at resolution 1.
SMALL = dict(max_particles=1024)


def _adapter_type(device):
    from pywgsmoke import gpu

    return gpu.device_adapter_info(device).get("adapter_type")


def test_a_simulation_runs_its_adapters_resolution(device):
    kind = _adapter_type(device)
    r = 1.0 if is_cpu_adapter(kind) else GPU_RESOLUTION  # 1.0 on lavapipe
    p = SimParams(**SMALL, emit_rate=0.0)
    sim = Simulation(p, device=device)
    assert sim.adapter_type == kind and sim.resolution == r
    assert sim.params == p.resolved(kind) and sim.params.resolution == 1.0
    assert sim.capacity == sim.params.max_particles == math.ceil(1024 * r**3)


@pytest.mark.slow
def test_a_simulation_at_resolution_1_5_has_r_cubed_the_particles(device):
    counts = {}
    for r in (1.0, 1.5):
        sim = Simulation(SimParams(**SMALL, resolution=r), device=device)
        assert sim.resolution == r and sim.params.resolution == 1.0
        assert sim.params.smoothing_radius == 0.06 / r
        assert sim.params.particle_mass == 5e-5 / r**3
        assert sim.capacity == math.ceil(1024 * r**3)
        sim.advance(0.5)
        counts[r] = sim.alive_count
        assert sim.read_particles().position.shape == (counts[r], 3)
    ratio = counts[1.5] / counts[1.0]
    assert counts[1.0] > 500 and abs(ratio / 1.5**3 - 1.0) < 0.2, counts
    # set_params resolves too, and compares resolved with resolved: the running parameters
    # with a change, or the scene's own with one, cost what the change costs.
    given = SimParams(**SMALL, resolution=1.5)
    sim.set_params(sim.params.replace(emit_rate=100.0))
    assert sim.params.emit_rate == 100.0 and sim.params.smoothing_radius == 0.04
    sim.set_params(given.replace(cooling=0.7))
    assert sim.params == given.resolved("CPU").replace(cooling=0.7)
    assert sim.alive_count >= counts[1.5]  # the particles stayed
    with pytest.raises(ValueError, match=r"max_particles=8192 at resolution 2: a running "
                       r"simulation keeps its capacity 3456"):
        sim.set_params(given.replace(resolution=2.0))
