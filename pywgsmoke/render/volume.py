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

SHADER = "render/volume.wgsl"


class SmokeVolumePass:
    def __init__(self, device, graph):
        self.device = device
        self.graph = graph
        self.splat_pipeline = gpu.compute_pipeline(device, SHADER, "splat")
        self.sat_x_pipeline = gpu.compute_pipeline(device, SHADER, "sat_x")
        self.sat_z_pipeline = gpu.compute_pipeline(device, SHADER, "sat_z")
        self.resolve_pipeline = gpu.compute_pipeline(device, SHADER, "resolve")
        self._key = None

    def _rebind(self, particle_buffer) -> None:
        g = self.graph
        self.splat_group = gpu.bind_group(self.device, self.splat_pipeline, {
            0: g.uniforms, 1: particle_buffer, 2: g.volume_cells, 15: g.uniforms,
        })
        self.sat_x_group = gpu.bind_group(self.device, self.sat_x_pipeline, {
            0: g.uniforms, 3: g.volume_cells, 5: g.volume_table,
        })
        self.sat_z_group = gpu.bind_group(self.device, self.sat_z_pipeline, {
            0: g.uniforms, 5: g.volume_table,
        })
        self.resolve_group = gpu.bind_group(self.device, self.resolve_pipeline, {
            0: g.uniforms, 3: g.volume_cells, 4: g.volume[1], 5: g.volume_table,
        })
        self._key = (g.generation, id(particle_buffer))
        self._held = particle_buffer  # keeps the id its own

    def encode(self, encoder, particle_buffer, capacity: int, timer=None) -> None:
        g = self.graph
        if self._key != (g.generation, id(particle_buffer)):
            self._rebind(particle_buffer)
        nx, ny, nz = g.volume_dims
        rec = gpu.PassRecorder(encoder, timer)
        rec.clear_buffer(g.volume_cells, 0, g.volume_cells.size)
        if capacity > 0:
            rec.dispatch("volume_splat", self.splat_pipeline, self.splat_group,
                         (-(-capacity // 256), 1, 1))
        rec.dispatch("volume_sat", self.sat_x_pipeline, self.sat_x_group,
                     (-(-(ny * nz) // 64), 1, 1))
        rec.dispatch("volume_sat", self.sat_z_pipeline, self.sat_z_group,
                     (-(-(nx * ny) // 64), 1, 1))
        rec.dispatch("volume_resolve", self.resolve_pipeline, self.resolve_group,
                     (-(-nx // 4), -(-ny // 4), -(-nz // 4)))
        rec.close()
