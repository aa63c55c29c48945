"""Recording the slices' many small render passes cheaply (a wgpu-native fast path).

A frame has 2 S slice passes (128 at 64 slices), each ``begin / set_pipeline / set_bind_group
/ draw_indirect / end``. wgpu-py turns the pass descriptor from dicts into C structs on every
``begin_render_pass``: most of a frame's Python time. The slices begin the same four
descriptors every frame, so :class:`FastPass` builds each C descriptor once, with wgpu-py's own
converters, and records a pass with five calls straight into wgpu-native. The first pass of
each (descriptor, pipeline, bind group) goes through wgpu-py's error-capturing ``libf``, so a
mistake raises; the same three again cannot fail differently, and go through the plain
``lib``, without the capture around each call. docs/benchmarks.md has what each saves. The
full-screen passes (FullscreenPass) use it too.

This leans on wgpu-py internals (``_api.new_struct_p``, ``libf``, ``lib``, ``._internal``),
which may change in any release: :func:`available` is True only for the wgpu-py series in
``KNOWN_SERIES``, checked by the tests, and only where those names are there. Otherwise, or
when a timer is given (timestamp writes live in the descriptor), the renderer records through
the public API. ``tests/test_render.py`` checks both paths draw the same image, and that an
unknown series gets the public one.
"""

from __future__ import annotations

import wgpu

#: wgpu-py (major, minor) series this was written and tested against.
KNOWN_SERIES = ((0, 32), (0, 33))

_api = None
try:  # pragma: no cover - depends on the installed wgpu
    from wgpu.backends.wgpu_native import _api as _wgpu_api

    if all(
        hasattr(_wgpu_api, name)
        for name in ("libf", "lib", "ffi", "new_struct_p", "new_array", "to_c_string_view")
    ) and hasattr(_wgpu_api.GPUCommandEncoder, "_create_render_pass_color_attachment"):
        _api = _wgpu_api
except ImportError:  # pragma: no cover
    _api = None


def available() -> bool:
    """Whether the installed wgpu-py is a known series with the internals this needs."""
    return _api is not None and tuple(wgpu.version_info[:2]) in KNOWN_SERIES


class FastPass:
    """One render pass descriptor (dict, as for ``begin_render_pass``) turned into C once.

    The views it names must outlive it (the RenderGraph holds them; a resize makes new passes).
    """

    def __init__(self, encoder, desc: dict):
        enc_cls = _api.GPUCommandEncoder
        colors = [enc_cls._create_render_pass_color_attachment(encoder, ca)
                  for ca in desc["color_attachments"]]
        c_colors = _api.new_array("WGPURenderPassColorAttachment[]", colors)
        depth = _api.ffi.NULL
        if desc.get("depth_stencil_attachment") is not None:
            depth = enc_cls._create_render_pass_stencil_attachment(
                encoder, desc["depth_stencil_attachment"]
            )
        self._struct = _api.new_struct_p(
            "WGPURenderPassDescriptor *",
            label=_api.to_c_string_view(desc.get("label", "")),
            colorAttachments=c_colors,
            colorAttachmentCount=len(colors),
            depthStencilAttachment=depth,
            timestampWrites=_api.ffi.NULL,
            occlusionQuerySet=_api.ffi.NULL,
        )
        self._keep = (colors, c_colors, depth, desc)
        self._checked: dict[tuple, tuple] = {}

    def _lib(self, *objects):
        """wgpu-py's error-capturing calls the first time these objects are recorded with
        this descriptor, the plain library's after that."""
        key = tuple(id(o) for o in objects)
        held = self._checked.get(key)
        if held is not None and all(a is b for a, b in zip(held, objects)):
            return _api.lib
        if len(self._checked) > 16:
            self._checked.clear()
        self._checked[key] = objects  # kept: their ids cannot be reused while they are here
        return _api.libf

    def draw_indirect(self, encoder, pipeline, group, args, offset: int) -> None:
        """begin, set_pipeline, set_bind_group(0), draw_indirect(args, offset), end."""
        libf = self._lib(pipeline, group, args)
        raw = libf.wgpuCommandEncoderBeginRenderPass(encoder._internal, self._struct)
        try:
            libf.wgpuRenderPassEncoderSetPipeline(raw, pipeline._internal)
            libf.wgpuRenderPassEncoderSetBindGroup(raw, 0, group._internal, 0, _api.ffi.NULL)
            if args is not None:
                libf.wgpuRenderPassEncoderDrawIndirect(raw, args._internal, offset)
            libf.wgpuRenderPassEncoderEnd(raw)
        finally:
            libf.wgpuRenderPassEncoderRelease(raw)

    def draw(self, encoder, pipeline, group, vertex_count: int) -> None:
        """begin, set_pipeline, set_bind_group(0), draw(vertex_count), end."""
        libf = self._lib(pipeline, group)
        raw = libf.wgpuCommandEncoderBeginRenderPass(encoder._internal, self._struct)
        try:
            libf.wgpuRenderPassEncoderSetPipeline(raw, pipeline._internal)
            libf.wgpuRenderPassEncoderSetBindGroup(raw, 0, group._internal, 0, _api.ffi.NULL)
            libf.wgpuRenderPassEncoderDraw(raw, vertex_count, 1, 0, 0)
            libf.wgpuRenderPassEncoderEnd(raw)
        finally:
            libf.wgpuRenderPassEncoderRelease(raw)

    def empty(self, encoder) -> None:
        """begin and end: the pass's load/clear and store only."""
        libf = _api.libf
        raw = libf.wgpuCommandEncoderBeginRenderPass(encoder._internal, self._struct)
        try:
            libf.wgpuRenderPassEncoderEnd(raw)
        finally:
            libf.wgpuRenderPassEncoderRelease(raw)
