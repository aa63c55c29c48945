"""The shaders stay within WebGPU's default limits, so they run in browsers and on strict
drivers: every compute pipeline is created on a default-limits device, the simulation and the
sort run there, and the limits naga does not check (workgroup memory) are checked here."""

import re

import numpy as np
import pytest
from wgsl_layout import type_layout, wgsl_struct_layouts

from pywgsmoke import gpu
from pywgsmoke.gpu import WEBGPU_DEFAULT_LIMITS


def wgsl_files():
    root = gpu.shader_dir()
    return sorted(str(p.relative_to(root)) for p in root.rglob("*.wgsl"))


def compute_entries():
    out = []
    for name in wgsl_files():
        code = gpu.load_source(name).code
        for match in re.finditer(r"@compute\s+@workgroup_size\(([^)]*)\)\s*fn\s+(\w+)", code):
            out.append((name, match.group(2), match.group(1)))
    return out


def constants(code: str) -> dict[str, int]:
    """Integer `const` and `override` declarations with literal values."""
    found = {}
    for match in re.finditer(r"(?:const|override)\s+(\w+)\s*:\s*[ui]32\s*=\s*(\d+)u?\s*;", code):
        found[match.group(1)] = int(match.group(2))
    return found


def evaluate(expr: str, consts: dict[str, int]) -> int:
    expr = expr.strip()
    expr = re.sub(r"\b(\d+)u\b", r"\1", expr)
    for name, value in consts.items():
        expr = re.sub(rf"\b{name}\b", str(value), expr)
    if not re.fullmatch(r"[\d\s+*/()-]+", expr):
        raise AssertionError(f"cannot evaluate {expr!r}")
    return int(eval(expr))  # noqa: S307 - digits and arithmetic only, checked above


def test_there_are_compute_entries():
    names = {entry for _, entry, _ in compute_entries()}
    # The report's stage names are all there (its simulate_particle_pressure is done by the
    # density pass, its simulate_particle_force by simulate_particle: sim.STAGES).
    for stage in ("emit_particle", "grid_particle_divide", "grid_particle_find_start",
                  "simulate_particle_density", "simulate_particle", "sort_particle_local",
                  "sort_particle", "sort_particle_local_inner"):
        assert stage in names


@pytest.mark.parametrize("file,entry,size", compute_entries(),
                         ids=[f"{f}:{e}" for f, e, _ in compute_entries()])
def test_workgroup_size_and_memory_within_defaults(file, entry, size):
    code = gpu.load_source(file).code
    consts = constants(code)
    dims = [evaluate(d, consts) for d in size.split(",")]
    invocations = int(np.prod(dims))
    assert invocations <= WEBGPU_DEFAULT_LIMITS["max-compute-invocations-per-workgroup"]
    total = 0
    structs = wgsl_struct_layouts(code)
    for match in re.finditer(r"var<workgroup>\s+\w+\s*:\s*(.+?);", code):
        ty = match.group(1)
        for name, value in consts.items():
            ty = re.sub(rf"\b{name}\b", str(value), ty)
        total += type_layout(ty, structs)[1]
    # Counted for the whole module: an upper bound on what any one entry point uses.
    assert total <= WEBGPU_DEFAULT_LIMITS["max-compute-workgroup-storage-size"], total


@pytest.mark.parametrize("file,entry,size", compute_entries(),
                         ids=[f"{f}:{e}" for f, e, _ in compute_entries()])
def test_pipeline_builds_on_a_default_limits_device(default_limits_device, file, entry, size):
    dev = default_limits_device
    module = dev.create_shader_module(code=gpu.load_source(file).code)
    pipeline = dev.create_compute_pipeline(
        layout="auto", compute={"module": module, "entry_point": entry})
    assert pipeline is not None


def test_simulation_runs_on_a_default_limits_device(default_limits_device):
    from pywgsmoke import SimParams, Simulation

    sim = Simulation(SimParams(max_particles=3000), device=default_limits_device)
    for _ in range(40):
        sim.step()
    s = sim.read_particles()
    assert len(s) > 0 and np.isfinite(s.position).all()
    assert (s.density > 0.3).all()


def test_sort_runs_on_a_default_limits_device(default_limits_device):
    from pywgsmoke.gpu.sort import sort_pairs

    rng = np.random.default_rng(0)
    keys = rng.integers(0, 2**32, 70001, dtype=np.uint64).astype(np.uint32)
    values = np.arange(len(keys), dtype=np.uint32)
    k, v = sort_pairs(keys, values, device=default_limits_device)
    np.testing.assert_array_equal(k, np.sort(keys))
    np.testing.assert_array_equal(keys[v], k)
