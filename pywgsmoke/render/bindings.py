"""The render shaders' bind groups: per WGSL file, each variable's binding number, its
declaration, and the resource it is bound to, defined here.

A pass binds by variable name (:func:`bind_group`); the number comes from this table.
``tests/test_render_bindings.py`` reads every ``@group(0) @binding(N) var`` of the render WGSL
and fails when a number, an address space or a type differs from the table, or a variable is
missing from it: two textures of one type swapped in a shader or here cannot go unnoticed.

A binding's ``resource`` is a :class:`RenderGraph` resource name (:meth:`RenderGraph.resource`)
or one the pass gives for the frame (``particles``: the source's particle buffer;
``draw_order``, ``slice_draws``, ``sort_keys``, ``sort_count``: the half-vector sort's buffers;
``view``: the texture a diagnostic view shows).
"""

from __future__ import annotations

from typing import NamedTuple

from .. import gpu


class Binding(NamedTuple):
    number: int
    type: str            # the WGSL type as declared: "texture_depth_2d", "array<u32>", "Frame"
    space: str = ""      # a buffer's address space and access: "uniform", "storage, read"
    resource: str = ""   # what is bound to it; "" = the resource of the variable's own name


#: The frame block's two views of one buffer (wgsl/render/frame.wgsl): its values as a
#: uniform, and the storage view that what a shader branches on is read from.
FRAME_VIEWS = {
    "frame": Binding(0, "Frame", "uniform"),
    "switches": Binding(15, "Frame", "storage, read", "frame"),
}
_READ = "storage, read"
_WRITE = "storage, read_write"
_DEPTH = "texture_depth_2d"
_COLOR = "texture_2d<f32>"

#: WGSL file -> variable -> Binding
TABLES: dict[str, dict[str, Binding]] = {
    "render/half_keys.wgsl": {
        **FRAME_VIEWS,
        "particles": Binding(1, "array<Particle>", _READ),
        "keys": Binding(2, "array<u32>", _WRITE, "sort_keys"),
        "values": Binding(3, "array<u32>", _WRITE, "draw_order"),
        "counter": Binding(4, "array<atomic<u32>>", _WRITE, "sort_count"),
        "sorted_count": Binding(5, "array<u32>", _READ, "sort_count"),
        "draw_args": Binding(6, "array<vec4<u32>>", _WRITE, "slice_draws"),
    },
    "render/shadow.wgsl": {
        "frame": FRAME_VIEWS["frame"],
    },
    "render/volume.wgsl": {
        **FRAME_VIEWS,
        "particles": Binding(1, "array<Particle>", _READ),
        "cells": Binding(2, "array<atomic<u32>>", _WRITE, "volume_cells"),
        "cell_sums": Binding(3, "array<u32>", _READ, "volume_cells"),
        "volume_out": Binding(4, "texture_storage_3d<rgba16float, write>", "", "volume"),
        "table": Binding(5, "array<u32>", _WRITE, "volume_table"),
    },
    "render/scene.wgsl": {
        **FRAME_VIEWS,
        "shadow_map": Binding(1, _DEPTH),
        "shadow_sampler": Binding(2, "sampler_comparison"),
        "light_buffer": Binding(3, _COLOR),
        "linear_sampler": Binding(4, "sampler"),
        "volume": Binding(5, "texture_3d<f32>"),
    },
    "render/slices.wgsl": {
        **FRAME_VIEWS,
        "particles": Binding(1, "array<Particle>", _READ),
        "order": Binding(2, "array<u32>", _READ, "draw_order"),
        "light_buffer": Binding(3, _COLOR),
        "linear_sampler": Binding(4, "sampler"),
        "shadow_map": Binding(5, _DEPTH),
        "shadow_sampler": Binding(6, "sampler_comparison"),
        "scene_depth": Binding(7, _DEPTH),
        "noise": Binding(8, "texture_3d<f32>"),
        "noise_sampler": Binding(9, "sampler"),
        "volume": Binding(10, "texture_3d<f32>"),
    },
    "render/fire_light.wgsl": {
        **FRAME_VIEWS,
        "particles": Binding(1, "array<Particle>", _READ),
        "partials": Binding(2, "array<FireSum>", _WRITE, "fire_partials"),
        "partial_sums": Binding(3, "array<FireSum>", _READ, "fire_partials"),
        "lights": Binding(4, "array<FireLight>", _WRITE, "fire_lights"),
        "volume": Binding(5, "texture_3d<f32>"),
        "linear_sampler": Binding(6, "sampler"),
    },
    "render/light_blur.wgsl": {
        "frame": FRAME_VIEWS["frame"],
        "light_buffer": Binding(1, _COLOR),
        "linear_sampler": Binding(2, "sampler"),
    },
    "render/inscatter.wgsl": {
        "frame": FRAME_VIEWS["frame"],
        "scene_depth": Binding(1, _DEPTH),
        "shadow_map": Binding(2, _DEPTH),
        "shadow_sampler": Binding(3, "sampler_comparison"),
        "light_buffer": Binding(4, _COLOR),
        "linear_sampler": Binding(5, "sampler"),
        "volume": Binding(6, "texture_3d<f32>"),
    },
    "render/shafts.wgsl": {
        "frame": FRAME_VIEWS["frame"],
        "scene_depth": Binding(1, _DEPTH),
        "eye_buffer": Binding(2, _COLOR),
        "linear_sampler": Binding(3, "sampler"),
        "occlusion": Binding(4, _COLOR),
    },
    "render/composite.wgsl": {
        **FRAME_VIEWS,
        "scene_color": Binding(1, _COLOR),
        "eye_buffer": Binding(2, _COLOR),
        "shafts": Binding(3, _COLOR),
        "linear_sampler": Binding(4, "sampler"),
        "hdr_image": Binding(5, _COLOR, "", "hdr"),
        "view_depth": Binding(6, _DEPTH, "", "view"),
        "view_color": Binding(7, _COLOR, "", "view"),
        "scene_depth": Binding(8, _DEPTH),
        "inscatter": Binding(9, _COLOR),
        "noise": Binding(10, "texture_3d<f32>"),
        "noise_sampler": Binding(11, "sampler"),
        "eye_place": Binding(12, _COLOR),
    },
}


def resource_of(shader: str, variable: str) -> str:
    """The resource name ``variable`` of ``shader`` is bound to."""
    binding = TABLES[shader][variable]
    return binding.resource or variable


def bind_group(device, pipeline, shader: str, variables, graph, given: dict | None = None):
    """A bind group of ``pipeline`` (made from ``shader``) over its ``variables``: each bound to
    ``given[resource]`` where the pass gives it, else to the graph's resource of that name."""
    table = TABLES[shader]
    given = given or {}
    resources = {}
    for variable in variables:
        resource = resource_of(shader, variable)
        value = given[resource] if resource in given else graph.resource(resource)
        resources[table[variable].number] = value
    return gpu.bind_group(device, pipeline, resources)
