"""Bitonic sort of u32 key/value pairs on the GPU, for any length, in place (the report's sort).

Three kernels of ``wgsl/sort.wgsl`` do the work: ``sort_particle_local`` sorts 512-element
blocks in workgroup memory, ``sort_particle`` does 1 to 4 steps of a longer stage with the
elements in registers, ``sort_particle_local_inner`` finishes each longer stage in workgroup
memory. The dispatch plan is made here, on the CPU, and can be printed (:func:`format_plan`).

The count to sort may live on the GPU (an atomic counter): then the plan is the capacity's and
a one-invocation kernel turns the count into indirect dispatch arguments, so nothing is read
back and a small count in a large capacity costs only the workgroups it needs.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np
import wgpu

from .. import gpu
from .hoststruct import Const, wgsl_text
from .recorder import PassRecorder

SHADER = "sort.wgsl"

#: Elements per workgroup in the local kernels (in workgroup memory: 4 KiB with the values).
BLOCK = 512
BLOCK_LOG2 = 9
#: Invocations per workgroup of ``sort_particle`` (the local kernels use 64, see sort.wgsl).
THREADS = 256
#: Most compare steps fused into one ``sort_particle`` dispatch: each invocation holds 8
#: elements in registers (16 for 4 steps measured slower per step on llvmpipe).
MAX_FUSED = 4

KERNELS = ("sort_particle_local", "sort_particle", "sort_particle_local_inner")
KIND = {name: i for i, name in enumerate(KERNELS)}
#: Timer pass name per kernel.
PASS_NAMES = {
    "sort_particle_local": "sort_local",
    "sort_particle": "sort_global",
    "sort_particle_local_inner": "sort_local_inner",
}



def sort_wgsl() -> str:
    """``gen/sort.wgsl``: the sizes and step kinds sort.wgsl shares with the plan."""
    return wgsl_text(
        Const("BLOCK", BLOCK, doc="Elements per workgroup in the local kernels."),
        Const("BLOCK_LOG2", BLOCK_LOG2),
        Const("THREADS", THREADS, doc="Invocations per workgroup of the global kernel."),
        Const("KIND_LOCAL", KIND["sort_particle_local"], doc="Kinds of step (a Step's first "
              "field)."),
        Const("KIND_GLOBAL", KIND["sort_particle"]),
        Const("KIND_LOCAL_INNER", KIND["sort_particle_local_inner"]),
    )


_SLOT = 256  # bytes per uniform slot: WebGPU's min-uniform-buffer-offset-alignment
_INT_COUNT_SLOTS = 64  # int counts encoded before one submit, at most (a ring)
_BIND_CACHE_SIZE = 16


# --------------------------------------------------------------------------------------------
# The plan


@dataclass(frozen=True)
class Step:
    """One dispatch.

    ``stage`` is log2 of the block length of the stage this step belongs to (the local kernel
    does stages 1 .. ``stage``). ``distances`` are the compare distances of its inner steps in
    elements, in order; a flip step (first of a stage) is listed with half its block as
    distance and marked in ``flips``. ``workgroups`` is for the plan's ``n``.
    """

    kernel: str
    stage: int
    distances: tuple[int, ...]
    flips: tuple[bool, ...]
    workgroups: int

    @property
    def kind(self) -> int:
        return KIND[self.kernel]

    @property
    def dist_log2(self) -> int:
        """log2 of the first distance (what the shader gets)."""
        return self.distances[0].bit_length() - 1 if self.kernel == "sort_particle" else 0

    def workgroups_for(self, n: int) -> int:
        """Workgroups this step needs when the count is ``n`` (0: skip it)."""
        return step_workgroups(self.kernel, self.stage, self.dist_log2, len(self.distances), n)

    def slot(self) -> bytes:
        """The step's uniform, as ``struct Step`` in sort.wgsl."""
        return struct.pack("<4I", self.kind, self.stage, self.dist_log2, len(self.distances))


def _stage_steps(stage: int) -> list[tuple[int, bool]]:
    """(distance, flip) of each compare step of stage ``stage`` (blocks of 2^stage)."""
    return [(1 << (stage - 1), True)] + [(1 << d, False) for d in range(stage - 2, -1, -1)]


def _split(count: int) -> list[int]:
    """``count`` global steps as consecutive dispatches of at most MAX_FUSED steps each,
    as even as possible (fewer dispatches, and no 1-step tail behind a 4-step one)."""
    chunks = -(-count // MAX_FUSED)
    base, extra = divmod(count, chunks)
    return [base + 1] * extra + [base] * (chunks - extra)


def step_workgroups(kernel: str, stage: int, dist_log2: int, steps: int, n: int) -> int:
    """Workgroups a step needs for ``n`` elements; twin of ``step_workgroups`` in sort.wgsl."""
    if n <= 1:
        return 0
    if kernel == "sort_particle_local":
        return -(-n // BLOCK)
    if (1 << (stage - 1)) >= n:  # the stage's half block holds everything: nothing to do
        return 0
    if kernel == "sort_particle_local_inner":
        return -(-n // BLOCK)
    chunk_log2 = dist_log2 + 1
    d0_log2 = chunk_log2 - (4 if steps == 4 else 3)  # groups of 8, or 16 for 4 steps
    # groups whose lowest element is below n (see sort_particle in sort.wgsl)
    groups = ((n >> chunk_log2) << d0_log2) + min(n & ((1 << chunk_log2) - 1), 1 << d0_log2)
    return -(-groups // THREADS)


def _stages(n: int) -> int:
    """log2 of the next power of two >= n (0 for n <= 1)."""
    return max(int(n) - 1, 0).bit_length()


def _plan_for(stages: int, n: int) -> list[Step]:
    steps: list[Step] = []
    if stages == 0:
        return steps
    local = min(stages, BLOCK_LOG2)
    pairs = [p for s in range(1, local + 1) for p in _stage_steps(s)]
    steps.append(_step("sort_particle_local", local, pairs, n))
    for stage in range(BLOCK_LOG2 + 1, stages + 1):
        pairs = _stage_steps(stage)
        global_pairs = [p for p in pairs if p[0] >= BLOCK]
        start = 0
        for size in _split(len(global_pairs)):
            steps.append(_step("sort_particle", stage, global_pairs[start : start + size], n))
            start += size
        steps.append(_step("sort_particle_local_inner", stage, pairs[len(global_pairs) :], n))
    return steps


def _step(kernel: str, stage: int, pairs: list[tuple[int, bool]], n: int) -> Step:
    distances = tuple(d for d, _ in pairs)
    flips = tuple(f for _, f in pairs)
    dist_log2 = distances[0].bit_length() - 1
    wg = step_workgroups(kernel, stage, dist_log2, len(distances), n)
    return Step(kernel, stage, distances, flips, wg)


def plan(n: int) -> list[Step]:
    """The dispatches that sort ``n`` elements (none for n <= 1)."""
    n = int(n)
    if n < 0:
        raise ValueError(f"n={n} is negative; it must be >= 0")
    return _plan_for(_stages(n), n)


def format_plan(n: int) -> str:
    """The plan for ``n`` as a table, one dispatch per line."""
    steps = plan(n)
    stages = _stages(n)
    compares = sum(len(s.distances) for s in steps)
    lines = [
        f"bitonic sort plan for n={n}: padded to 2^{stages}={1 << stages if n > 1 else 0} "
        f"(virtually), block {BLOCK}, {len(steps)} dispatches, {compares} compare steps"
    ]
    lines.append(f"{'#':>3}  {'kernel':<26} {'stage':>5} {'workgroups':>10}  distances (F = flip)")
    for i, s in enumerate(steps):
        dist = " ".join(f"{d}{'F' if f else ''}" for d, f in zip(s.distances, s.flips, strict=True))
        stage = f"1-{s.stage}" if s.kernel == "sort_particle_local" else str(s.stage)
        lines.append(f"{i:>3}  {s.kernel:<26} {stage:>5} {s.workgroups:>10}  {dist}")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Float keys


def float_keys(a: np.ndarray) -> np.ndarray:
    """Order-preserving u32 keys of float32 ``a``; twin of ``f32_to_sortable_u32`` in
    wgsl/sort_keys.wgsl. -0.0 sorts just below +0.0; every NaN maps to 0xFFFFFFFF."""
    a = np.asarray(a)
    if a.dtype != np.float32:
        raise ValueError(f"float_keys needs float32 values, got dtype {a.dtype}")
    bits = a.view(np.uint32)
    out = np.where(bits & np.uint32(0x80000000), ~bits, bits | np.uint32(0x80000000))
    out[(bits & np.uint32(0x7FFFFFFF)) > np.uint32(0x7F800000)] = 0xFFFFFFFF
    return out.astype(np.uint32)


def float_keys_inverse(u: np.ndarray) -> np.ndarray:
    """The float32 values of keys made by :func:`float_keys` (NaNs come back as a NaN)."""
    u = np.asarray(u)
    if u.dtype != np.uint32:
        raise ValueError(f"float_keys_inverse needs uint32 keys, got dtype {u.dtype}")
    bits = np.where(u & np.uint32(0x80000000), u & np.uint32(0x7FFFFFFF), ~u)
    return bits.astype(np.uint32).view(np.float32)


# --------------------------------------------------------------------------------------------
# The sorter


def max_capacity(device) -> int:
    """The largest count a sorter on ``device`` handles: a u32 array in one storage binding,
    and the local kernels' workgroups in one dispatch dimension."""
    limits = device.limits
    return min(
        limits["max-storage-buffer-binding-size"] // 4,
        limits["max-compute-workgroups-per-dimension"] * BLOCK,
    )


def _check_capacity(device, capacity) -> int:
    if isinstance(capacity, bool) or not isinstance(capacity, (int, np.integer)):
        raise ValueError(f"capacity must be an int, got {capacity!r}")
    capacity = int(capacity)
    if capacity < 1:
        raise ValueError(f"capacity={capacity} is below the minimum 1")
    limit = max_capacity(device)
    if capacity > limit:
        raise ValueError(
            f"capacity={capacity} is above this device's limit {limit} "
            f"(max-storage-buffer-binding-size / 4 = "
            f"{device.limits['max-storage-buffer-binding-size'] // 4}, "
            f"max-compute-workgroups-per-dimension * {BLOCK} = "
            f"{device.limits['max-compute-workgroups-per-dimension'] * BLOCK})"
        )
    return capacity


def _layout_entry(binding: int, kind: str, dynamic: bool = False) -> dict:
    buffer_type = {
        "rw": wgpu.BufferBindingType.storage,
        "ro": wgpu.BufferBindingType.read_only_storage,
        "uniform": wgpu.BufferBindingType.uniform,
    }[kind]
    return {
        "binding": binding,
        "visibility": wgpu.ShaderStage.COMPUTE,
        "buffer": {"type": buffer_type, "has_dynamic_offset": dynamic},
    }


def _layouts(device) -> tuple:
    """(sort bind group layout, prepare bind group layout, their pipeline layouts), per device."""

    def make():
        sort_bgl = device.create_bind_group_layout(
            label="sort",
            entries=[
                _layout_entry(0, "rw"),
                _layout_entry(1, "rw"),
                _layout_entry(2, "ro", dynamic=True),  # the count: state slot
                _layout_entry(3, "uniform", dynamic=True),  # the step
            ],
        )
        prep_bgl = device.create_bind_group_layout(
            label="sort_prepare",
            entries=[
                _layout_entry(4, "ro"),
                _layout_entry(5, "rw"),
                _layout_entry(6, "rw"),
                _layout_entry(7, "ro"),
                _layout_entry(8, "uniform"),
            ],
        )
        return (
            sort_bgl,
            prep_bgl,
            device.create_pipeline_layout(bind_group_layouts=[sort_bgl]),
            device.create_pipeline_layout(bind_group_layouts=[prep_bgl]),
        )

    return gpu.cached(device, ("sort layouts",), make)


def _pipeline(device, entry: str, layout, constants: dict | None = None):
    return gpu.compute_pipeline(device, SHADER, entry, constants, layout=layout)


def _is_int(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


class BitonicSorter:
    """Sorts key/value u32 pairs ascending by key, in place in GPU buffers, up to ``capacity``.

    Made once (pipelines, the plan's uniforms, bind groups cached per buffer pair) and then
    :meth:`encode`-d every frame.
    """

    def __init__(self, device, capacity: int):
        self.device = device
        self.capacity = _check_capacity(device, capacity)
        self.steps = plan(self.capacity)
        sort_bgl, prep_bgl, sort_layout, prep_layout = _layouts(device)
        self._sort_bgl = sort_bgl
        self._prep_bgl = prep_bgl
        self._pipelines = {name: _pipeline(device, name, sort_layout) for name in KERNELS}
        self._wide = _pipeline(device, "sort_particle", sort_layout, {"WIDE": True})
        self._prepare = _pipeline(device, "sort_prepare", prep_layout)

        usage = wgpu.BufferUsage
        nslots = max(len(self.steps), 1)
        slots = bytearray(_SLOT * nslots)
        for i, s in enumerate(self.steps):
            slots[_SLOT * i : _SLOT * i + 16] = s.slot()
        # Read as uniforms by the sort kernels and as storage by sort_prepare.
        self._slots = device.create_buffer_with_data(
            label="sort steps", data=bytes(slots), usage=usage.UNIFORM | usage.STORAGE
        )
        # Slot 0: the count sort_prepare copies from a GPU counter; then a ring of int counts.
        self._state = device.create_buffer(
            label="sort state",
            size=_SLOT * (1 + _INT_COUNT_SLOTS),
            usage=usage.STORAGE | usage.COPY_DST,
        )
        self._ring = 0
        self._indirect = device.create_buffer(
            label="sort dispatch args",
            size=max(12 * nslots, 16),
            usage=usage.STORAGE | usage.INDIRECT,
        )
        self._sort_groups: dict[tuple[int, int], tuple] = {}
        self._prepare_groups: dict[tuple[int, int], tuple] = {}
        self._word_uniforms: dict[int, object] = {}

    @property
    def nbytes(self) -> int:
        """Bytes of the sorter's own GPU buffers (plan, state, indirect arguments)."""
        return (self._slots.size + self._state.size + self._indirect.size
                + sum(b.size for b in self._word_uniforms.values()))

    # -- validation ---------------------------------------------------------------------------

    def _check_buffer(self, name: str, buf) -> None:
        if not isinstance(buf, wgpu.GPUBuffer):
            raise ValueError(f"{name} must be a wgpu.GPUBuffer, got {type(buf).__name__}")
        if not buf.usage & wgpu.BufferUsage.STORAGE:
            raise ValueError(f"{name} lacks STORAGE usage (usage={buf.usage})")
        need = 4 * self.capacity
        if buf.size < need:
            raise ValueError(
                f"{name} holds {buf.size} bytes, below the {need} bytes that capacity="
                f"{self.capacity} u32 elements need"
            )

    def _check_count(self, count):
        if _is_int(count):
            count = int(count)
            if not 0 <= count <= self.capacity:
                raise ValueError(f"count={count} is outside 0 .. capacity={self.capacity}")
            return count
        if not (isinstance(count, tuple) and len(count) == 2):
            raise ValueError(f"count must be an int or (gpu_buffer, byte_offset), got {count!r}")
        buf, offset = count
        if not isinstance(buf, wgpu.GPUBuffer) or not buf.usage & wgpu.BufferUsage.STORAGE:
            raise ValueError(f"count buffer must be a wgpu.GPUBuffer with STORAGE usage: {buf!r}")
        if not _is_int(offset) or offset < 0 or offset % 4 or offset + 4 > buf.size:
            raise ValueError(
                f"count byte_offset={offset!r} must be a multiple of 4 in 0 .. {buf.size - 4} "
                f"(the count buffer's size {buf.size} minus 4)"
            )
        return (buf, int(offset))

    # -- bind groups (cached: the sorter runs every frame on the same buffers) -----------------

    def _sort_group(self, keys_buf, values_buf):
        key = (id(keys_buf), id(values_buf))
        hit = self._sort_groups.get(key)
        if hit is None:
            if len(self._sort_groups) >= _BIND_CACHE_SIZE:
                self._sort_groups.clear()
            group = self.device.create_bind_group(
                layout=self._sort_bgl,
                entries=[
                    _entry(0, keys_buf, 0, 4 * self.capacity),
                    _entry(1, values_buf, 0, 4 * self.capacity),
                    _entry(2, self._state, 0, 16),
                    _entry(3, self._slots, 0, 16),
                ],
            )
            # The buffers are kept so their ids stay theirs while the entry lives.
            hit = (group, keys_buf, values_buf)
            self._sort_groups[key] = hit
        return hit[0]

    def _prepare_group(self, count_buf, offset: int):
        key = (id(count_buf), offset)
        hit = self._prepare_groups.get(key)
        if hit is None:
            if len(self._prepare_groups) >= _BIND_CACHE_SIZE:
                self._prepare_groups.clear()
            # A storage binding's offset must be 256-aligned: bind from the aligned offset
            # below and tell the shader the count's word in it.
            base = offset - offset % _SLOT
            size = min(_SLOT, count_buf.size - base) // 4 * 4
            word = (offset - base) // 4
            uniform = self._word_uniforms.get(word)
            if uniform is None:
                uniform = self.device.create_buffer_with_data(
                    data=struct.pack("<4I", word, self.capacity, 0, 0),
                    usage=wgpu.BufferUsage.UNIFORM,
                )
                self._word_uniforms[word] = uniform
            nslots = max(len(self.steps), 1)
            group = self.device.create_bind_group(
                layout=self._prep_bgl,
                entries=[
                    _entry(4, count_buf, base, size),
                    _entry(5, self._state, 0, 16),
                    _entry(6, self._indirect, 0, self._indirect.size),
                    _entry(7, self._slots, 0, _SLOT * nslots),
                    _entry(8, uniform, 0, 16),
                ],
            )
            hit = (group, count_buf)
            self._prepare_groups[key] = hit
        return hit[0]

    # -- recording ----------------------------------------------------------------------------

    def encode(self, rec: PassRecorder, keys_buf, values_buf, count) -> None:
        """Record the sort of ``keys_buf`` / ``values_buf`` [0, count) through ``rec``.

        ``count`` is an int (0 .. capacity) or ``(buffer, byte_offset)`` of a u32 in a
        STORAGE buffer, read on the GPU (clamped to the capacity). Elements at index >= count
        are left untouched. Under the recorder's timer the passes are timed as "sort_local",
        "sort_global" and "sort_local_inner". An int count is written with
        ``queue.write_buffer`` into one of 64 ring slots, so up to 64 int-count sorts can be
        encoded before one submit.
        """
        self._check_buffer("keys_buf", keys_buf)
        self._check_buffer("values_buf", values_buf)
        count = self._check_count(count)
        if not self.steps:
            return
        group = self._sort_group(keys_buf, values_buf)

        if isinstance(count, int):
            if count <= 1:
                return
            self._ring = self._ring % _INT_COUNT_SLOTS + 1
            state_offset = _SLOT * self._ring
            self.device.queue.write_buffer(
                self._state, state_offset, struct.pack("<4I", count, 0, 0, 0)
            )
            work = [(i, s, s.workgroups_for(count)) for i, s in enumerate(self.steps)]
            work = [(i, s, wg) for i, s, wg in work if wg > 0]
        else:
            state_offset = 0
            work = [(i, s, None) for i, s in enumerate(self.steps)]
            # The count on the GPU becomes every step's indirect arguments.
            rec.dispatch("sort_local", self._prepare, self._prepare_group(*count), (1, 1, 1))
        for i, s, wg in work:
            wide = s.kernel == "sort_particle" and len(s.distances) == 4
            pipeline = self._wide if wide else self._pipelines[s.kernel]
            if wg is None:
                rec.dispatch(PASS_NAMES[s.kernel], pipeline, group,
                             indirect=(self._indirect, 12 * i), offsets=[state_offset, _SLOT * i])
            else:
                rec.dispatch(PASS_NAMES[s.kernel], pipeline, group, (wg, 1, 1),
                             offsets=[state_offset, _SLOT * i])


def _entry(binding: int, buf, offset: int, size: int) -> dict:
    return {"binding": binding, "resource": {"buffer": buf, "offset": offset, "size": size}}


# --------------------------------------------------------------------------------------------
# numpy convenience


def _check_pairs(keys, values) -> tuple[np.ndarray, np.ndarray]:
    for name, a in (("keys", keys), ("values", values)):
        if not isinstance(a, np.ndarray):
            raise ValueError(f"{name} must be a numpy array, got {type(a).__name__}")
        if a.dtype != np.uint32:
            raise ValueError(f"{name} must have dtype uint32, got {a.dtype}")
        if a.ndim != 1:
            raise ValueError(f"{name} must be 1-D, got shape {a.shape}")
    if keys.shape != values.shape:
        raise ValueError(f"keys has {keys.size} elements but values has {values.size}")
    return np.ascontiguousarray(keys), np.ascontiguousarray(values)


def sort_pairs(keys: np.ndarray, values: np.ndarray, device=None) -> tuple[np.ndarray, np.ndarray]:
    """``(keys sorted ascending, values in that order)`` for 1-D uint32 arrays, on the GPU.

    Not stable: values of equal keys come out in an unspecified order.
    """
    keys, values = _check_pairs(keys, values)
    n = keys.size
    device = device or gpu.get_device()
    if n == 0:
        return keys.copy(), values.copy()
    limit = max_capacity(device)
    if n > limit:
        raise ValueError(f"{n} pairs are above this device's limit {limit}")
    sorter = BitonicSorter(device, n)
    kbuf = gpu.upload(device, keys, label="sort keys")
    vbuf = gpu.upload(device, values, label="sort values")
    encoder = device.create_command_encoder()
    rec = PassRecorder(encoder)
    sorter.encode(rec, kbuf, vbuf, n)
    rec.close()
    device.queue.submit([encoder.finish()])
    return (gpu.download(device, kbuf, np.uint32, n),
            gpu.download(device, vbuf, np.uint32, n))
