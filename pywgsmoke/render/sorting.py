"""HalfVectorSort: the frame's one sort of the living particles along the half vector.

On the GPU, with no readback: clear a counter; ``build_keys`` appends (key, slot) for every
living slot (lifetime > 0), key = ``f32_to_sortable_u32(dot(position, half_vector))``;
:class:`pywgsmoke.gpu.sort.BitonicSorter` sorts the pairs ascending, reading the count from the
counter; ``slice_args`` writes one ``draw_indirect`` record per slice from that count. After
:meth:`HalfVectorSort.encode`, ``values`` holds the pool slots in drawing order
(``draw_order``) and ``draw_args`` the slices (``slice_draws``). :class:`SortPass` is the step
of the frame that records it.
"""

from __future__ import annotations

import wgpu

from .. import gpu
from ..gpu.sort import BitonicSorter
from . import bindings
from .passes import RenderPass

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
        self.args_group = self._bind(self.args_pipeline, "slice_args")
        self.keys_group = None
        self.workgroups = -(-self.capacity // 256)

    #: compute entry point -> the WGSL variables its pipeline binds
    VARIABLES = {
        "build_keys": ("frame", "switches", "particles", "keys", "values", "counter"),
        "slice_args": ("frame", "sorted_count", "draw_args"),
    }

    def _bind(self, pipeline, entry: str, particles=None):
        given = {"sort_keys": self.keys, "draw_order": self.values, "sort_count": self.counter,
                 "slice_draws": self.draw_args, "particles": particles}
        return bindings.bind_group(self.device, pipeline, SHADER, self.VARIABLES[entry],
                                   self.graph, given)

    def bind(self, particle_buffer) -> None:
        """Bind the keys' pass to the particle buffer it sorts."""
        self.keys_group = self._bind(self.keys_pipeline, "build_keys", particle_buffer)

    def encode(self, encoder, timer=None) -> None:
        rec = gpu.PassRecorder(encoder, timer)
        rec.clear_buffer(self.counter, 0, 16)
        rec.dispatch("sort_keys", self.keys_pipeline, self.keys_group, (self.workgroups, 1, 1))
        self.sorter.encode(rec, self.keys, self.values, (self.counter, 0))
        rec.dispatch("slice_args", self.args_pipeline, self.args_group,
                     (-(-self.slices // 64), 1, 1))
        rec.close()


class SortPass(RenderPass):
    """The frame's half-vector sort (the frame's HalfVectorSort, one per pool capacity)."""

    SHADER = SHADER
    VARIABLES = HalfVectorSort.VARIABLES
    reads = ("particles",)
    writes = ("sort_keys", "sort_count", "draw_order", "slice_draws")

    def bind(self, frame) -> None:
        frame.sort.bind(frame.particles)

    def encode(self, encoder, frame, timer=None) -> None:
        sort = frame.sort
        if frame.capacity > 0:
            sort.encode(encoder, timer)
        else:
            # Nothing to sort: the slices draw nothing (but still clear their targets).
            encoder.clear_buffer(sort.draw_args, 0, sort.draw_args.size)
