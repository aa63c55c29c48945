"""Pipelines and bind groups: one cache for every GPU object made from a description (shader
modules, compute and render pipelines), and one bind-group helper."""

from __future__ import annotations

import wgpu

from .shaders import ShaderError, load_source, rewrite_error

_cache: dict[tuple, tuple] = {}


def cached(device, key: tuple, make):
    """``make()`` once per device and ``key``: a new Renderer or Simulation (the window makes
    new ones when its parameters change) reuses what the last one compiled. The device is kept
    beside its object, so a recycled ``id()`` cannot match."""
    full_key = (id(device), *key)
    hit = _cache.get(full_key)
    if hit is None or hit[0] is not device:
        hit = (device, make())
        _cache[full_key] = hit
    return hit[1]


def shader_module(device, name: str):
    """The compiled shader module of WGSL file ``name`` (relative to the shader folder)."""

    def make():
        source = load_source(name)
        try:
            return device.create_shader_module(label=name, code=source.code)
        except wgpu.GPUError as exc:
            raise ShaderError(rewrite_error(source, str(exc))) from None

    return cached(device, ("module", name), make)


def compute_pipeline(device, name: str, entry_point: str, constants: dict | None = None,
                     layout="auto"):
    """A compute pipeline for ``entry_point`` of shader file ``name``.

    ``constants`` are WGSL override constants; ``layout`` a GPUPipelineLayout, or "auto" (the
    bindings the entry point uses). Cached: asking again costs a dictionary lookup.
    """
    const_key = tuple(sorted((constants or {}).items()))
    layout_key = layout if layout == "auto" else id(layout)

    def make():
        stage = {"module": shader_module(device, name), "entry_point": entry_point}
        if constants:
            stage["constants"] = {k: float(v) for k, v in constants.items()}
        try:
            return device.create_compute_pipeline(
                label=f"{name}:{entry_point}", layout=layout, compute=stage)
        except wgpu.GPUError as exc:
            raise ShaderError(f"{name}:{entry_point}: {exc}") from None

    return cached(device, ("compute", name, entry_point, const_key, layout_key), make)


def render_pipeline(device, key: tuple, **descriptor):
    """``device.create_render_pipeline(**descriptor)``, cached under ``key`` (which must name
    everything in the descriptor that varies)."""
    return cached(device, ("render", *key), lambda: device.create_render_pipeline(**descriptor))


def bind_group(device, pipeline, resources: dict[int, object], group: int = 0):
    """A bind group for ``pipeline``'s group ``group``.

    ``resources`` maps binding -> a GPUBuffer (whole), (buffer, offset, size), or any other
    resource (texture view, sampler, a ready resource dict)."""
    entries = []
    for binding, res in sorted(resources.items()):
        if isinstance(res, tuple):
            buf, offset, size = res
            res = {"buffer": buf, "offset": offset, "size": size}
        elif isinstance(res, wgpu.GPUBuffer):
            res = {"buffer": res, "offset": 0, "size": res.size}
        entries.append({"binding": binding, "resource": res})
    return device.create_bind_group(layout=pipeline.get_bind_group_layout(group), entries=entries)
