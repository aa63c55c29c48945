"""HalfVectorSort: the frame's one sort of the living particles along the half vector.

On the GPU, with no readback: clear a counter; ``build_keys`` appends (key, slot) for every
living slot (lifetime > 0), key = ``f32_to_sortable_u32(dot(position, half_vector))``;
:class:`pywgsmoke.gpu.sort.BitonicSorter` sorts the pairs ascending, reading the count from the
counter; ``slice_args`` writes one ``draw_indirect`` record per slice from that count. After
:meth:`encode`, ``values`` holds the pool slots in drawing order and ``draw_args`` the slices.
"""

from __future__ import annotations

import wgpu

from .. import gpu
from ..gpu.sort import BitonicSorter

SHADER = "render/half_keys.wgsl"
_BU = wgpu.BufferUsage


class HalfVectorSort:
    """Buffers and pipelines for pools of ``capacity`` slots and ``slices`` slices."""

    def __init__(self, device, graph, capacity: int, slices: int):
        self.device = device
        self.graph = graph
        self.capacity = int(capacity)
        self.slices = int(slices)
        size = 4 * max(self.capacity, 4)
        usage = _BU.STORAGE | _BU.COPY_SRC
        self.keys = device.create_buffer(label="sort keys", size=size, usage=usage)
        self.values = device.create_buffer(label="sort values (slots)", size=size, usage=usage)
        # Count of living particles: written by build_keys, read by the sorter and slice_args.
        self.counter = device.create_buffer(
            label="sort count", size=16, usage=_BU.STORAGE | _BU.COPY_DST | _BU.COPY_SRC
        )
        self.draw_args = device.create_buffer(
            label="slice draw args", size=16 * self.slices,
            usage=_BU.STORAGE | _BU.INDIRECT | _BU.COPY_SRC | _BU.COPY_DST,
        )
        self.sorter = BitonicSorter(device, max(self.capacity, 1))
        self.keys_pipeline = gpu.compute_pipeline(device, SHADER, "build_keys")
        self.args_pipeline = gpu.compute_pipeline(device, SHADER, "slice_args")
        self.args_group = gpu.bind_group(device, self.args_pipeline, {
            0: graph.uniforms, 5: self.counter, 6: self.draw_args,
        })
        self._keys_group = None
        self._keys_buffer = None
        self.workgroups = -(-self.capacity // 256)

    def _bind_particles(self, particle_buffer) -> None:
        self._keys_group = gpu.bind_group(self.device, self.keys_pipeline, {
            0: self.graph.uniforms,
            1: particle_buffer,
            2: self.keys,
            3: self.values,
            4: self.counter,
            15: self.graph.uniforms,
        })
        self._keys_buffer = particle_buffer

    def encode(self, encoder, particle_buffer, timer=None) -> None:
        if particle_buffer is not self._keys_buffer:
            self._bind_particles(particle_buffer)
        rec = gpu.PassRecorder(encoder, timer)
        rec.clear_buffer(self.counter, 0, 16)
        rec.dispatch("sort_keys", self.keys_pipeline, self._keys_group, (self.workgroups, 1, 1))
        self.sorter.encode(rec, self.keys, self.values, (self.counter, 0))
        rec.dispatch("slice_args", self.args_pipeline, self.args_group,
                     (-(-self.slices // 64), 1, 1))
        rec.close()
