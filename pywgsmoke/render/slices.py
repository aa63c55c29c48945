"""SlicePass: the smoke, in half-angle slices alternating an eye pass and a light pass.

For slice s = 0 .. S-1 (in the sort's order, nearest the sun first):

1. eye pass into ``graph.eye_buffer`` (premultiplied rgba16float). Each fragment reads
   ``scene_depth`` (a texture, not an attachment): the part of the particle's sphere in front
   of the opaque scene sets its opacity (soft particles), or a hard depth test. Lit per
   fragment (or at the particle's centre) by the light buffer (the slices before it), the
   opaque shadow map and the smoke volume's sky light. Blend front to back
   (one-minus-dst-alpha, one) or back to front (one, one-minus-src-alpha), by the half vector.
2. light pass into ``graph.light_buffer`` from the sun: rgb blended (one, one-minus-src) with
   the sprite's absorption per channel, so 1 - rgb is the light transmitted; alpha keeps the
   nearest smoke depth (blend op min).
3. with ``RenderParams.light_blur``, the light buffer blurred (:class:`LightBlurPass`).

The light buffer is cleared to (1 - light colour, depth 1) in a pass of its own before the first
eye pass reads it; the first eye pass clears the eye buffer to 0. A frame with no particles
still leaves both valid. Draws are indirect (``HalfVectorSort.draw_args``).
All render pass descriptors and bind groups are made in :meth:`SlicePass.bind`, once per
resize / particle buffer / sort.
"""

from __future__ import annotations

from .. import gpu
from . import bindings, fastpass
from .graph import HDR_FORMAT, color_target
from .lightblur import LightBlurPass
from .noise import NOISE_SIZE
from .passes import RenderPass

SHADER = "render/slices.wgsl"

#: Eye buffer blending, premultiplied colour. Front to back ("under"): what is drawn later lies
#: behind, so it only shows through the coverage still free. Back to front ("over").
BLEND_FRONT_TO_BACK = {
    "color": {"src_factor": "one-minus-dst-alpha", "dst_factor": "one", "operation": "add"},
    "alpha": {"src_factor": "one-minus-dst-alpha", "dst_factor": "one", "operation": "add"},
}
BLEND_BACK_TO_FRONT = {
    "color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
    "alpha": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
}
#: Light buffer: dst' = src + dst (1 - src) per channel, i.e. (1 - dst') = (1 - dst)(1 - src):
#: transmittance multiplies. Alpha: the minimum light depth of the smoke seen so far.
BLEND_LIGHT = {
    "color": {"src_factor": "one", "dst_factor": "one-minus-src", "operation": "add"},
    "alpha": {"src_factor": "one", "dst_factor": "one", "operation": "min"},
}


def _sprite_pipeline(device, module, vs: str, fs: str, blend: dict, octaves: int,
                     detail_octaves: int, targets: int = 1):
    constants = {"SCATTERING_OCTAVES": octaves, "NOISE_TEXELS": NOISE_SIZE,
                 "DETAIL_OCTAVES": detail_octaves}
    return gpu.render_pipeline(
        device, (SHADER, vs, fs, repr(blend), octaves, detail_octaves, targets),
        label=f"{vs}/{fs}",
        layout="auto",
        vertex={"module": module, "entry_point": vs, "buffers": [], "constants": constants},
        primitive={"topology": "triangle-list", "cull_mode": "none"},
        multisample={"count": 1},
        fragment={
            "module": module, "entry_point": fs,
            "targets": [color_target(HDR_FORMAT, blend)] * targets,
            "constants": constants,
        },
    )


class SlicePass(RenderPass):
    SHADER = SHADER
    #: vertex entry point -> the WGSL variables its pipelines bind
    VARIABLES = {
        "vs_eye": ("frame", "switches", "particles", "order", "light_buffer", "linear_sampler",
                   "shadow_map", "shadow_sampler", "scene_depth", "noise", "noise_sampler",
                   "volume"),
        "vs_light": ("frame", "switches", "particles", "order", "noise", "noise_sampler"),
    }
    reads = ("particles", "draw_order", "slice_draws", "light_buffer", "shadow_map",
             "scene_depth", "noise", "volume", "fire_lights")
    writes = ("eye_buffer", "eye_place", "light_buffer", "light_blurred")

    def __init__(self, device, graph, light_color, fast: bool = True, octaves: int = 1,
                 detail_octaves: int = 1, fine_edge: bool = False):
        self.device = device
        self.graph = graph
        # Record with pre-built C descriptors (fastpass) unless timed or unavailable.
        self.fast = fast and fastpass.available()
        self._fast_passes = None
        self.blur = LightBlurPass(device, graph)
        self.set_octaves(octaves, detail_octaves, fine_edge)
        self.light_clear = (*(1.0 - c for c in light_color), 1.0)

    def set_octaves(self, octaves: int, detail_octaves: int, fine_edge: bool = False) -> None:
        """The multiple-scattering octaves (RenderParams.scattering_octaves), a pipeline
        constant of the eye pass, the detail noise's (RenderParams.detail_octaves), of both
        passes, and whether the eye pass also writes ``eye_place`` (RenderParams.fine_edge:
        a second target). Bind again after a change."""
        module = gpu.shader_module(self.device, SHADER)
        self.octaves, self.detail_octaves, self.fine_edge = octaves, detail_octaves, fine_edge
        fs, targets = ("fs_eye_fine", 2) if fine_edge else ("fs_eye", 1)
        self.eye_front_to_back = _sprite_pipeline(
            self.device, module, "vs_eye", fs, BLEND_FRONT_TO_BACK, octaves, detail_octaves,
            targets)
        self.eye_back_to_front = _sprite_pipeline(
            self.device, module, "vs_eye", fs, BLEND_BACK_TO_FRONT, octaves, detail_octaves,
            targets)
        self.light_pipeline = _sprite_pipeline(
            self.device, module, "vs_light", "fs_light", BLEND_LIGHT, 1, detail_octaves)

    def set_light_color(self, light_color) -> bool:
        """The sun's colour, which the light buffer is cleared to the complement of. True
        when it changed, and the pass must be bound again (its descriptors hold the clear
        value): a sphere dragged through the smoke sets the scene every frame with the same
        sun."""
        clear = (*(1.0 - c for c in light_color), 1.0)
        if clear == self.light_clear:
            return False
        self.light_clear = clear
        return True

    def _group(self, pipeline, entry: str, frame):
        given = {"particles": frame.particles, "draw_order": frame.sort.values}
        return bindings.bind_group(self.device, pipeline, SHADER, self.VARIABLES[entry],
                                   self.graph, given)

    def bind(self, frame) -> None:
        g = self.graph
        # Both eye pipelines share the layout shape but auto layouts are per pipeline.
        self.eye_groups = {
            True: self._group(self.eye_front_to_back, "vs_eye", frame),
            False: self._group(self.eye_back_to_front, "vs_eye", frame),
        }
        self.light_group = self._group(self.light_pipeline, "vs_light", frame)

        targets = (g.eye_buffer, g.eye_place) if self.fine_edge else (g.eye_buffer,)

        def eye(load: str) -> dict:
            return {
                "label": "slice eye",
                "color_attachments": [{
                    "view": t.view, "load_op": load, "store_op": "store",
                    "clear_value": (0.0, 0.0, 0.0, 0.0),
                } for t in targets],
            }

        def light(load: str) -> dict:
            return {
                "label": "slice light",
                "color_attachments": [{
                    "view": g.light_buffer.view, "load_op": load, "store_op": "store",
                    "clear_value": self.light_clear,
                }],
            }

        self.eye_descs = (eye("clear"), eye("load"))
        self.light_descs = (light("clear"), light("load"))
        self._fast_passes = None  # rebuilt from these descriptors on first use
        self.blur.bind(frame)

    def encode(self, encoder, frame, timer=None) -> None:
        """Record all slices (the frame's sort encoded earlier in this encoder); with
        RenderParams.light_blur, blur the light buffer after each slice's light pass."""
        sort = frame.sort
        blur = frame.params.light_blur > 0.0
        front_to_back = frame.front_to_back
        eye_pipeline = self.eye_front_to_back if front_to_back else self.eye_back_to_front
        eye_group = self.eye_groups[front_to_back]
        light_pipeline, light_group = self.light_pipeline, self.light_group
        args = sort.draw_args
        if self.fast and timer is None:
            self._encode_fast(encoder, eye_pipeline, eye_group, args, sort.slices, blur)
            return
        eye_first, eye_next = self.eye_descs
        light_clear, light_next = self.light_descs
        # The light buffer is cleared before the first eye pass reads it (slice 0 is lit by
        # the unattenuated sun, not by the previous frame's smoke).
        gpu.begin_render_pass(encoder, timer, "slices_light_clear", light_clear).end()
        for s in range(sort.slices):
            rp = gpu.begin_render_pass(encoder, timer, "slices_eye", eye_next if s else eye_first)
            rp.set_pipeline(eye_pipeline)
            rp.set_bind_group(0, eye_group)
            rp.draw_indirect(args, 16 * s)
            rp.end()
            rp = gpu.begin_render_pass(encoder, timer, "slices_light", light_next)
            rp.set_pipeline(light_pipeline)
            rp.set_bind_group(0, light_group)
            rp.draw_indirect(args, 16 * s)
            rp.end()
            if blur:
                self.blur.encode(encoder, frame, timer)

    def _encode_fast(self, encoder, eye_pipeline, eye_group, args, slices: int,
                     blur: bool) -> None:
        """The same passes as :meth:`encode`, through :class:`fastpass.FastPass`."""
        if self._fast_passes is None:
            self._fast_passes = tuple(fastpass.FastPass(encoder, d) for d in (
                *self.eye_descs, *self.light_descs, self.blur.desc))
        eye_first, eye_next, light_clear, light_next, blur_pass = self._fast_passes
        light_pipeline, light_group = self.light_pipeline, self.light_group
        light_clear.empty(encoder)
        eye_first.draw_indirect(encoder, eye_pipeline, eye_group, args, 0)
        light_next.draw_indirect(encoder, light_pipeline, light_group, args, 0)
        if blur:
            self.blur.encode(encoder, fast=blur_pass)
        for s in range(1, slices):
            eye_next.draw_indirect(encoder, eye_pipeline, eye_group, args, 16 * s)
            light_next.draw_indirect(encoder, light_pipeline, light_group, args, 16 * s)
            if blur:
                self.blur.encode(encoder, fast=blur_pass)
