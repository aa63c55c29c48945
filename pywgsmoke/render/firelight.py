"""FireLightPass: the fire's glow reduced to a few point lights on the GPU, every frame.

Two compute dispatches (``wgsl/render/fire_light.wgsl``): ``partial`` sums each workgroup's
glowing particles per light (the nearest of the frame's fire anchors takes each), ``total``
sums the partials and writes the lights (their glow's centre and spread, rgb intensity); a
copy puts them into the frame block's ``fire_lights``, which the opaque scene and the slices
then light by (lighting.wgsl). Nothing comes back to the CPU. Skipped, the lights left at 0,
when RenderParams.fire_light is 0 or the frame has no fire anchor.
"""

from __future__ import annotations

from .. import gpu
from . import bindings
from .frame import FIRE_LIGHT, FIRE_SUM, FRAME, MAX_FIRE_LIGHTS
from .passes import RenderPass

SHADER = "render/fire_light.wgsl"
#: Particles a workgroup of ``partial`` sums (fire_light.wgsl's GROUP).
GROUP = 64
#: Where the lights go in the frame block, bytes.
LIGHTS_OFFSET = FRAME.dtype.fields["fire_lights"][1]


class FireLightPass(RenderPass):
    SHADER = SHADER
    #: compute entry point -> the WGSL variables its pipeline binds
    VARIABLES = {
        "partial": ("frame", "switches", "particles", "partials", "volume", "linear_sampler"),
        "total": ("frame", "partial_sums", "lights"),
    }
    reads = ("particles", "volume")
    #: ``fire_lights``: the lights, in their buffer and copied into the frame block, where
    #: the scene's colour pass and the slices read them.
    writes = ("fire_partials", "fire_lights")
    when = "fire_light > 0 and the source has fire"

    def __init__(self, device, graph):
        self.device = device
        self.graph = graph
        self.pipelines = {entry: gpu.compute_pipeline(device, SHADER, entry)
                          for entry in self.VARIABLES}
        self.lights = gpu.storage_buffer(device, FIRE_LIGHT.size * MAX_FIRE_LIGHTS,
                                         label="fire lights")
        # Set by the renderer each frame: the source has fire anchors and fire_light > 0.
        self.active = False

    def wanted(self, frame) -> bool:
        return self.active

    def bind(self, frame) -> None:
        groups = max(1, -(-frame.capacity // GROUP))
        # Sized exactly: the total reads every partial the buffer holds.
        self.partials = gpu.storage_buffer(self.device, FIRE_SUM.size * MAX_FIRE_LIGHTS * groups,
                                           label="fire partials")
        self.groups_x = groups
        given = {"particles": frame.particles, "fire_partials": self.partials,
                 "fire_lights": self.lights}
        self.groups = {
            entry: bindings.bind_group(self.device, self.pipelines[entry], SHADER, variables,
                                       self.graph, given)
            for entry, variables in self.VARIABLES.items()
        }

    def encode(self, encoder, frame, timer=None) -> None:
        rec = gpu.PassRecorder(encoder, timer)
        rec.dispatch("fire_partial", self.pipelines["partial"], self.groups["partial"],
                     (self.groups_x, 1, 1))
        rec.dispatch("fire_total", self.pipelines["total"], self.groups["total"], (1, 1, 1))
        rec.copy_buffer_to_buffer(self.lights, 0, self.graph.uniforms, LIGHTS_OFFSET,
                                  FIRE_LIGHT.size * MAX_FIRE_LIGHTS)
        rec.close()
