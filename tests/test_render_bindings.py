"""The render passes' resources by name: every ``@binding(N) var`` of the render WGSL has the
number, address space and type pywgsmoke/render/bindings.py gives it; every pass binds only
variables its shader declares, on resources it says it reads or writes; the frame's passes
read nothing before a pass (or the graph) makes it; docs/design.md shows that list."""

import re
from pathlib import Path

import pytest

from pywgsmoke.gpu import load_source, shader_dir
from pywgsmoke.render import Renderer, bindings
from pywgsmoke.render.composite import VIEWS
from pywgsmoke.render.graph import FIXED
from pywgsmoke.render.passes import check_order, data_flow

DECLARATION = re.compile(
    r"@group\((\d+)\)\s*@binding\((\d+)\)\s*var(?:<([^>]*)>)?\s+(\w+)\s*:\s*([^;]+);")
RENDER_WGSL = sorted(p.relative_to(shader_dir()).as_posix()
                     for p in (shader_dir() / "render").glob("*.wgsl"))


def declarations(code: str) -> dict[str, bindings.Binding]:
    code = re.sub(r"//[^\n]*", "", code)
    found = {}
    for group, number, space, name, wgsl_type in DECLARATION.findall(code):
        assert group == "0", f"{name} in group {group}"
        space = ", ".join(part.strip() for part in space.split(",")) if space else ""
        found[name] = (int(number), space, " ".join(wgsl_type.split()))
    return found


def _table(path):
    return {name: (b.number, b.space, b.type) for name, b in bindings.TABLES[path].items()}


@pytest.mark.parametrize("path", RENDER_WGSL)
def test_every_binding_is_in_its_table(path):
    declared = declarations(load_source(path).code)
    if not declared:
        assert path not in bindings.TABLES
        return
    assert path in bindings.TABLES, f"{path} declares bindings; render/bindings.py has no table"
    assert declared == _table(path)


def test_every_table_is_a_shader():
    assert set(bindings.TABLES) <= set(RENDER_WGSL)
    for path, table in bindings.TABLES.items():
        numbers = [b.number for b in table.values()]
        assert len(set(numbers)) == len(numbers), path


def test_two_depth_textures_swapped_are_caught():
    # shadow_map and scene_depth are both texture_depth_2d: only their names tell them apart.
    code = load_source("render/slices.wgsl").code
    swapped = (code.replace("var shadow_map:", "var SWAP:")
               .replace("var scene_depth:", "var shadow_map:")
               .replace("var SWAP:", "var scene_depth:"))
    assert declarations(swapped) != _table("render/slices.wgsl")


@pytest.fixture(scope="module")
def renderer(device):
    return Renderer(device, (32, 18))


def _passes(renderer):
    return (*renderer.passes, renderer.slices.blur)


def test_passes_bind_declared_variables_on_what_they_read_or_write(renderer):
    for p in _passes(renderer):
        name = type(p).__name__
        table = bindings.TABLES[p.SHADER]
        for entry, variables in p.VARIABLES.items():
            for variable in variables:
                assert variable in table, f"{name}.{entry} binds {variable}, not in {p.SHADER}"
                resource = bindings.resource_of(p.SHADER, variable)
                if resource in FIXED or resource == "view":
                    continue
                assert resource in p.reads + p.writes, f"{name} binds {resource} unannounced"
    # The diagnostic views show textures the composite says it reads.
    assert set(VIEWS) - {"final"} <= set(renderer.composite.reads)


def test_every_named_resource_exists(renderer):
    known = set(renderer.graph.textures) | {"particles", "sort_keys", "sort_count",
                                           "draw_order", "slice_draws", "volume_cells",
                                           "volume_table", "target", "fire_partials",
                                           "fire_lights"}
    for p in _passes(renderer):
        assert set(p.reads + p.writes) <= known, type(p).__name__
        for variables in p.VARIABLES.values():
            for variable in variables:
                resource = bindings.resource_of(p.SHADER, variable)
                if resource not in ("particles", "view", "sort_keys", "sort_count",
                                    "draw_order", "slice_draws", "fire_partials",
                                    "fire_lights"):
                    renderer.graph.resource(resource)


def test_frame_order_reads_only_what_is_made(renderer):
    check_order(renderer.passes)
    passes = list(renderer.passes)
    # The scene's colour drawn before the slices would read a light buffer nothing made yet.
    passes.remove(renderer.scene_color)
    passes.insert(passes.index(renderer.slices), renderer.scene_color)
    with pytest.raises(ValueError, match="light_buffer"):
        check_order(passes)



def test_design_doc_shows_the_frame(renderer):
    design = (Path(__file__).resolve().parent.parent / "docs" / "design.md").read_text()
    assert data_flow(renderer.passes) in design
