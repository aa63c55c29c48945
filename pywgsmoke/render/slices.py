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
All render pass descriptors and bind groups are made once per resize / particle buffer.
"""

from __future__ import annotations

from .. import gpu
from . import fastpass
from .graph import HDR_FORMAT, color_target
from .lightblur import LightBlurPass
from .noise import NOISE_SIZE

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


def _sprite_pipeline(device, module, vs: str, fs: str, blend: dict, octaves: int):
    constants = {"SCATTERING_OCTAVES": octaves, "NOISE_TEXELS": NOISE_SIZE}
    return gpu.render_pipeline(
        device, (SHADER, vs, fs, repr(blend), octaves),
        label=f"{vs}/{fs}",
        layout="auto",
        vertex={"module": module, "entry_point": vs, "buffers": [], "constants": constants},
        primitive={"topology": "triangle-list", "cull_mode": "none"},
        multisample={"count": 1},
        fragment={
            "module": module, "entry_point": fs, "targets": [color_target(HDR_FORMAT, blend)],
            "constants": constants,
        },
    )


class SlicePass:
    def __init__(self, device, graph, light_color, fast: bool = True, octaves: int = 1):
        self.device = device
        self.graph = graph
        # Record with pre-built C descriptors (fastpass) unless timed or unavailable.
        self.fast = fast and fastpass.available()
        self._fast_passes = None
        self.blur = LightBlurPass(device, graph)
        self.set_octaves(octaves)
        self.light_clear = (*(1.0 - c for c in light_color), 1.0)

    def set_octaves(self, octaves: int) -> None:
        """The multiple-scattering octaves (RenderParams.scattering_octaves), a pipeline
        constant of the eye pass."""
        module = gpu.shader_module(self.device, SHADER)
        self.octaves = octaves
        self.eye_front_to_back = _sprite_pipeline(
            self.device, module, "vs_eye", "fs_eye", BLEND_FRONT_TO_BACK, octaves)
        self.eye_back_to_front = _sprite_pipeline(
            self.device, module, "vs_eye", "fs_eye", BLEND_BACK_TO_FRONT, octaves)
        self.light_pipeline = _sprite_pipeline(
            self.device, module, "vs_light", "fs_light", BLEND_LIGHT, 1)
        self._key = None

    def set_light_color(self, light_color) -> None:
        """The sun's colour, which the light buffer is cleared to the complement of. The
        passes' descriptors are made again only when it changes: a sphere dragged through
        the smoke sets the scene every frame with the same sun."""
        clear = (*(1.0 - c for c in light_color), 1.0)
        if clear != self.light_clear:
            self.light_clear = clear
            self._key = None

    def _rebind(self, particle_buffer, order_buffer) -> None:
        g = self.graph
        d = self.device
        # Both eye pipelines share the layout shape but auto layouts are per pipeline.
        resources = {
            0: g.uniforms, 1: particle_buffer, 2: order_buffer, 3: g.light_buffer[1],
            4: g.linear_sampler, 5: g.shadow_map[1], 6: g.shadow_sampler, 7: g.scene_depth[1],
            8: g.noise[1], 9: g.noise_sampler, 10: g.volume[1],
            15: g.uniforms,  # the frame block's storage view, which the shaders branch on
        }
        self.eye_groups = {
            True: gpu.bind_group(d, self.eye_front_to_back, resources),
            False: gpu.bind_group(d, self.eye_back_to_front, resources),
        }
        self.light_group = gpu.bind_group(d, self.light_pipeline, {
            0: g.uniforms, 1: particle_buffer, 2: order_buffer, 8: g.noise[1],
            9: g.noise_sampler, 15: g.uniforms,
        })

        def eye(load: str) -> dict:
            return {
                "label": "slice eye",
                "color_attachments": [{
                    "view": g.eye_buffer[1], "load_op": load, "store_op": "store",
                    "clear_value": (0.0, 0.0, 0.0, 0.0),
                }],
            }

        def light(load: str) -> dict:
            return {
                "label": "slice light",
                "color_attachments": [{
                    "view": g.light_buffer[1], "load_op": load, "store_op": "store",
                    "clear_value": self.light_clear,
                }],
            }

        self.eye_descs = (eye("clear"), eye("load"))
        self.light_descs = (light("clear"), light("load"))
        self._fast_passes = None  # rebuilt from these descriptors on first use
        self._key = (g.generation, id(particle_buffer), id(order_buffer))
        self._held = (particle_buffer, order_buffer)  # keep the ids theirs

    def encode(self, encoder, particle_buffer, sort, front_to_back: bool, timer=None,
               blur: bool = False) -> None:
        """Record all slices. ``sort``: the HalfVectorSort encoded earlier in this encoder;
        ``blur``: blur the light buffer after each slice's light pass."""
        key = (self.graph.generation, id(particle_buffer), id(sort.values))
        if key != self._key:
            self._rebind(particle_buffer, sort.values)
        self.blur.refresh()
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
                self.blur.encode(encoder, timer)

    def _encode_fast(self, encoder, eye_pipeline, eye_group, args, slices: int,
                     blur: bool) -> None:
        """The same passes as :meth:`encode`, through :class:`fastpass.FastPass`."""
        if self._fast_passes is None or self._fast_passes[-1] is not self.blur.desc:
            self._fast_passes = (
                *(fastpass.FastPass(encoder, d) for d in (*self.eye_descs, *self.light_descs,
                                                          self.blur.desc)),
                self.blur.desc,
            )
        eye_first, eye_next, light_clear, light_next, blur_pass, _ = self._fast_passes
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
