"""SmokeVolumePass: the smoke's extinction on a coarse grid, and the sky light through it.

Four compute dispatches after clearing ``graph.volume_cells``: ``splat`` adds each living
particle's extinction to the 8 cells around it; ``sat_x`` and ``sat_z`` make each horizontal
layer's summed-area table of the sums (``graph.volume_table``); ``resolve`` writes
``graph.volume`` (r = the fraction of the sky's light reaching the cell through the smoke in a
45-degree cone above it, g = the extinction in 1/m). The slices darken the smoke's ambient
light by it, the opaque scene its sky light, and the in-scattering dims the air behind smoke
with it. Skipped when nothing reads it (ambient occlusion off and no ray-marched
in-scattering).
"""

from __future__ import annotations

from .. import gpu
from . import bindings
from .passes import RenderPass

SHADER = "render/volume.wgsl"


class SmokeVolumePass(RenderPass):
    SHADER = SHADER
    #: compute entry point -> the WGSL variables its pipeline binds
    VARIABLES = {
        "splat": ("frame", "switches", "particles", "cells"),
        "sat_x": ("frame", "cell_sums", "table"),
        "sat_z": ("frame", "table"),
        "resolve": ("frame", "cell_sums", "volume_out", "table"),
    }
    reads = ("particles",)
    writes = ("volume_cells", "volume_table", "volume")
    when = "ambient occlusion, the march, or the inscatter view"

    def __init__(self, device, graph):
        self.device = device
        self.graph = graph
        self.pipelines = {entry: gpu.compute_pipeline(device, SHADER, entry)
                          for entry in self.VARIABLES}

    def wanted(self, frame) -> bool:
        p = frame.params
        return p.ambient_occlusion or p.shafts == "march" or frame.view == "inscatter"

    def bind(self, frame) -> None:
        given = {"particles": frame.particles}
        self.groups = {
            entry: bindings.bind_group(self.device, self.pipelines[entry], SHADER, variables,
                                       self.graph, given)
            for entry, variables in self.VARIABLES.items()
        }

    def encode(self, encoder, frame, timer=None) -> None:
        g = self.graph
        nx, ny, nz = g.volume_dims
        pipelines, groups = self.pipelines, self.groups
        rec = gpu.PassRecorder(encoder, timer)
        rec.clear_buffer(g.volume_cells, 0, g.volume_cells.size)
        if frame.capacity > 0:
            rec.dispatch("volume_splat", pipelines["splat"], groups["splat"],
                         (-(-frame.capacity // 256), 1, 1))
        rec.dispatch("volume_sat", pipelines["sat_x"], groups["sat_x"],
                     (-(-(ny * nz) // 64), 1, 1))
        rec.dispatch("volume_sat", pipelines["sat_z"], groups["sat_z"],
                     (-(-(nx * ny) // 64), 1, 1))
        rec.dispatch("volume_resolve", pipelines["resolve"], groups["resolve"],
                     (-(-nx // 4), -(-ny // 4), -(-nz // 4)))
        rec.close()
