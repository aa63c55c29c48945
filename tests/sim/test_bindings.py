"""The simulation's bind group: every ``@binding(N) var`` in its WGSL has the number
pywgsmoke/sim/bindings.py gives that variable, and every kernel binds only variables that
exist, on buffers the Simulation has."""

import re

import pytest

from pywgsmoke.gpu import load_source, shader_dir
from pywgsmoke.sim import lanes
from pywgsmoke.sim.bindings import BINDINGS
from pywgsmoke.sim.kernels import KERNELS

#: Every kernel table: the simulation's and the lane path's.
TABLES = {"sim": KERNELS, "lanes": lanes.KERNELS}
ALL = [(table, name) for table, kernels in TABLES.items() for name in sorted(kernels)]

DECLARATION = re.compile(r"@group\((\d+)\)\s*@binding\((\d+)\)\s*var(?:<[^>]*>)?\s+(\w+)")
SIM_WGSL = sorted(p.relative_to(shader_dir()).as_posix()
                  for p in (shader_dir() / "sim").rglob("*.wgsl"))


def declarations(code: str) -> list[tuple[int, int, str]]:
    code = re.sub(r"//[^\n]*", "", code)
    return [(int(g), int(b), name) for g, b, name in DECLARATION.findall(code)]


def test_the_simulation_has_wgsl_files():
    assert len(SIM_WGSL) >= 12 and "sim/common.wgsl" in SIM_WGSL


@pytest.mark.parametrize("path", SIM_WGSL)
def test_every_binding_has_its_number(path):
    for group, number, name in declarations((shader_dir() / path).read_text()):
        assert group == 0, f"{path}: {name} in group {group}"
        assert name in BINDINGS, f"{path}: variable {name!r} is not in sim/bindings.py"
        assert number == BINDINGS[name].number, (
            f"{path}: {name} at @binding({number}), sim/bindings.py says "
            f"{BINDINGS[name].number}")


def test_numbers_are_unique():
    numbers = [b.number for b in BINDINGS.values()]
    assert len(set(numbers)) == len(numbers)


def test_a_wrong_number_is_caught():
    bad = "@group(0) @binding(3) var<storage, read_write> pool: array<vec4<f32>>;"
    (group, number, name), = declarations(bad)
    assert number != BINDINGS[name].number


@pytest.mark.parametrize("table,kernel", ALL, ids=[f"{t}:{k}" for t, k in ALL])
def test_kernel_variables_are_declared_in_its_file(table, kernel):
    spec = TABLES[table][kernel]
    declared = {name for _, _, name in declarations(load_source(spec.file).code)}
    missing = set(spec.variables) - declared
    assert not missing, f"{kernel} binds {missing}, which {spec.file} does not declare"
    assert set(spec.rebind) <= set(spec.variables)


@pytest.mark.parametrize("path", ["plain", "lanes"])
@pytest.mark.parametrize("grid_sort", ["counting", "bitonic"])
def test_every_kernel_of_a_build_binds_on_the_device(device, path, grid_sort):
    # Bind groups are made against each pipeline's own layout: a variable listed that the
    # entry point does not use, or one it uses that is not listed, fails here.
    from simcase import make

    sim = make(device, sph_path=path, grid_sort=grid_sort)
    table = TABLES["lanes"] if path == "lanes" else KERNELS
    made = [(KERNELS, sim.kernels, ("emit_reserve", "emit_particle", *sim.grid.kernel_names,
                                    "dead_return")),
            (table, sim.sph.kernels, sim.sph.kernel_names)]
    for kernels, kernel_set, names in made:
        assert all(name in kernel_set for name in names)
        for name in names:
            for variable in kernels[name].variables:
                buffer = kernels[name].rebind.get(variable, BINDINGS[variable].buffer)
                assert buffer in sim.buffers, (name, variable)


def test_the_plain_path_binds_none_of_the_lane_paths_buffers(device):
    from simcase import make

    sim = make(device, sph_path="plain")
    assert not {"neighbours", "groups", "list_refs", "dense_groups"} & set(sim.buffers)
