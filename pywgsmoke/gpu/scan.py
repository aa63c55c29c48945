"""Exclusive prefix sum of u32 on the GPU (``wgsl/scan.wgsl``), for the counting-sort grid.

Level 0 scans the input in blocks of 1024 and writes block totals; each further level scans
the totals of the one below until one block remains; then the scanned totals are added back,
level by level. Every buffer and bind group is made once for a fixed length; a scan may then
run over only the first n elements, n read on the GPU (``count_from``), with as many
workgroups as n needs (indirect dispatches planned by ``scan_plan``).
"""

from __future__ import annotations

import numpy as np
import wgpu

from .. import gpu
from .hoststruct import Const, wgsl_text

#: Elements a workgroup scans (SCAN_BLOCK in scan.wgsl); a multiple of its 64 invocations.
BLOCK = 1024
FILE = "scan.wgsl"


def scan_wgsl() -> str:
    """``gen/scan.wgsl``: the block length the levels are sized by."""
    return wgsl_text(Const("SCAN_BLOCK", BLOCK, doc="Elements a workgroup scans."))


def level_sizes(n: int) -> list[int]:
    """Element counts per level: n, ceil(n / BLOCK), ... down to one block's worth."""
    sizes = [n]
    while sizes[-1] > BLOCK:
        sizes.append(-(-sizes[-1] // BLOCK))
    return sizes


class PrefixScan:
    """Exclusive scan of ``n`` u32 from one storage buffer into another (n >= 1)."""

    def __init__(self, device, n: int, input_buf, output_buf, label: str = "scan"):
        if n < 1:
            raise ValueError(f"n={n}: a scan needs at least one element")
        if n > BLOCK * gpu.WEBGPU_DEFAULT_LIMITS["max-compute-workgroups-per-dimension"]:
            raise ValueError(f"n={n}: at most {BLOCK * 65535} elements")
        self.device, self.n, self.label = device, n, label
        self.sizes = level_sizes(n)
        usage = wgpu.BufferUsage
        # raw[k]: block totals of level k (input of level k+1); scanned[k]: level k+1 scanned.
        self.raw = [gpu.storage_buffer(device, 4 * (-(-s // BLOCK)), label=f"scan totals {k}")
                    for k, s in enumerate(self.sizes)]
        self.scanned = [gpu.storage_buffer(device, 4 * s, label=f"scan level {k + 1}")
                        for k, s in enumerate(self.sizes[1:])]
        self._uniforms = []
        for s in self.sizes:
            data = np.array([s, 0, 0, 0], np.uint32).tobytes()
            self._uniforms.append(device.create_buffer_with_data(
                data=data, usage=usage.UNIFORM | usage.COPY_DST))
        # The plan of a shorter scan (count_from): each level's ScanLevel, then the levels'
        # dispatch args (x, y, z).
        depth = len(self.sizes)
        levels = np.zeros((depth, 4), np.uint32)
        levels[:, 0] = self.sizes
        levels[0, 1] = depth
        self._plan_levels = device.create_buffer_with_data(
            data=levels.tobytes(), usage=usage.STORAGE | usage.COPY_SRC | usage.COPY_DST)
        self._plan_args = gpu.storage_buffer(device, 12 * depth, label="scan plan",
                                             extra_usage=usage.INDIRECT)
        plan = gpu.compute_pipeline(device, FILE, "scan_plan")
        self._plan = (plan, gpu.bind_group(device, plan, {4: self._plan_levels,
                                                          5: self._plan_args}))
        self._planned = False
        blocks = gpu.compute_pipeline(device, FILE, "scan_blocks")
        add = gpu.compute_pipeline(device, FILE, "scan_add")
        self._passes = []
        ins = [input_buf, *self.raw[:-1]]
        outs = [output_buf, *self.scanned]
        for k, s in enumerate(self.sizes):
            group = gpu.bind_group(device, blocks, {
                0: ins[k], 1: outs[k], 2: self.raw[k], 3: self._uniforms[k]})
            self._passes.append((blocks, group, -(-s // BLOCK), k))
        for k in range(len(self.sizes) - 2, -1, -1):
            group = gpu.bind_group(device, add, {
                1: outs[k], 2: self.scanned[k], 3: self._uniforms[k]})
            self._passes.append((add, group, -(-self.sizes[k] // BLOCK), k))

    @property
    def nbytes(self) -> int:
        """Bytes of the scan's own GPU buffers (the levels' totals and uniforms)."""
        return sum(b.size for b in (*self.raw, *self.scanned, *self._uniforms,
                                    self._plan_levels, self._plan_args))

    @property
    def total(self) -> tuple[object, int]:
        """(buffer, byte offset) of the sum of all elements, after encode()."""
        return self.raw[-1], 0

    def count_from(self, recorder, buffer, offset: int) -> None:
        """Scan only the first n elements from now on, n (1 to the length made for) read on
        the GPU from the u32 at ``offset`` of ``buffer``, with the workgroups n needs: the rest
        of the output is left as it was, and the total is the first n's. Recorded through
        ``recorder``: the copy of n, the plan (one invocation), the levels' lengths into
        their uniforms."""
        recorder.copy_buffer_to_buffer(buffer, offset, self._plan_levels, 0, 4)
        pipeline, group = self._plan
        recorder.dispatch(self.label, pipeline, group, (1, 1, 1))
        for k, uniform in enumerate(self._uniforms):
            recorder.copy_buffer_to_buffer(self._plan_levels, 16 * k, uniform, 0, 4)
        self._planned = True

    def encode(self, recorder) -> None:
        """Record the levels through a :class:`pywgsmoke.gpu.PassRecorder` (one compute pass
        for all, or a timed pass each under ``label``)."""
        for pipeline, group, groups, level in self._passes:
            if self._planned:
                recorder.dispatch(self.label, pipeline, group,
                                  indirect=(self._plan_args, 12 * level))
            else:
                recorder.dispatch(self.label, pipeline, group, (groups,))


def exclusive_scan(values: np.ndarray, device=None) -> tuple[np.ndarray, int]:
    """Exclusive scan of a numpy uint32 array on the GPU; returns (scan, total)."""
    values = np.ascontiguousarray(values)
    if values.dtype != np.uint32 or values.ndim != 1:
        raise ValueError(f"values: need a 1-D uint32 array, got {values.dtype} {values.shape}")
    device = device or gpu.get_device()
    if len(values) == 0:
        return values.copy(), 0
    src = gpu.upload(device, values)
    dst = gpu.storage_buffer(device, values.nbytes)
    scan = PrefixScan(device, len(values), src, dst)
    encoder = device.create_command_encoder()
    recorder = gpu.PassRecorder(encoder)
    scan.encode(recorder)
    recorder.close()
    device.queue.submit([encoder.finish()])
    out = gpu.download(device, dst, np.uint32, len(values))
    buf, offset = scan.total
    total = int(gpu.download(device, buf, np.uint32, 1, offset)[0])
    return out, total
