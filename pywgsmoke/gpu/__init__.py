"""The GPU context: adapter and device choice, shader loading, pipeline creation, timing.

Everything that talks to wgpu about *which* GPU and *how* shaders are built lives here, so the
simulation and the renderer only ask for pipelines by file and entry point.
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import wgpu

#: Environment variable: pick the adapter whose name contains this text (case-insensitive).
ADAPTER_ENV = "PYWGSMOKE_ADAPTER"

#: The limits the project raises above WebGPU's defaults, when the adapter allows it. Only
#: buffer sizes: they decide how many particles fit. Everything else stays at the defaults so
#: the shaders run in browsers and on strict drivers too.
RAISED_LIMITS = ("max-storage-buffer-binding-size", "max-buffer-size")

#: Features used when present. Without timestamp-query the timer falls back to wall clock.
OPTIONAL_FEATURES = ("timestamp-query",)

#: WebGPU's default limits that the shaders must respect (checked by tests/test_portability.py).
WEBGPU_DEFAULT_LIMITS = {
    "max-compute-invocations-per-workgroup": 256,
    "max-compute-workgroup-size-x": 256,
    "max-compute-workgroup-size-y": 256,
    "max-compute-workgroup-size-z": 64,
    "max-compute-workgroup-storage-size": 16384,
    "max-compute-workgroups-per-dimension": 65535,
    "max-storage-buffers-per-shader-stage": 8,
    "max-uniform-buffers-per-shader-stage": 12,
    "max-storage-buffer-binding-size": 134217728,
    "max-uniform-buffer-binding-size": 65536,
    "max-buffer-size": 268435456,
    "max-bind-groups": 4,
    "max-bindings-per-bind-group": 1000,
    "max-dynamic-uniform-buffers-per-pipeline-layout": 8,
    "max-dynamic-storage-buffers-per-pipeline-layout": 4,
    "max-sampled-textures-per-shader-stage": 16,
    "max-samplers-per-shader-stage": 16,
    "max-storage-textures-per-shader-stage": 4,
    "max-texture-dimension-1d": 8192,
    "max-texture-dimension-2d": 8192,
    "max-texture-dimension-3d": 2048,
    "max-texture-array-layers": 256,
    "max-color-attachments": 8,
    "max-color-attachment-bytes-per-sample": 32,
    "max-vertex-buffers": 8,
    "max-vertex-attributes": 16,
    "max-vertex-buffer-array-stride": 2048,
    "max-inter-stage-shader-variables": 16,
    "min-uniform-buffer-offset-alignment": 256,
    "min-storage-buffer-offset-alignment": 256,
}


class NoAdapterError(RuntimeError):
    """No WebGPU adapter could be found (no GPU driver and no lavapipe)."""


NO_ADAPTER_HINT = (
    "no WebGPU adapter found: install a GPU driver, or Mesa's software Vulkan driver "
    "lavapipe (Debian/Ubuntu: apt-get install mesa-vulkan-drivers)"
)

_HARDWARE_TYPES = ("DiscreteGPU", "IntegratedGPU", "VirtualGPU")


def _adapter_name(adapter) -> str:
    info = adapter.info
    return info.get("device") or info.get("description") or info.get("vendor") or "unknown"


def describe_adapter(adapter) -> str:
    """One line: device name, adapter type and backend."""
    info = adapter.info
    kind = info.get("adapter_type", "?")
    return f"{_adapter_name(adapter)} ({kind}, {info.get('backend_type', '?')})"


def enumerate_adapters() -> list:
    """Every adapter wgpu can see, in the order wgpu lists them."""
    return list(wgpu.gpu.enumerate_adapters_sync())


def _rank(adapter) -> tuple:
    info = adapter.info
    hardware = info.get("adapter_type") in _HARDWARE_TYPES
    discrete = info.get("adapter_type") == "DiscreteGPU"
    # Vulkan/Metal/D3D12 before the GL backend: compute and timestamps are better supported.
    native = info.get("backend_type") in ("Vulkan", "Metal", "D3D12")
    return (hardware, discrete, native)


def choose_adapter(name: str | None = None):
    """The adapter the project uses.

    ``name`` (or the ``PYWGSMOKE_ADAPTER`` environment variable) selects the first adapter whose
    device name, description or vendor contains it. Otherwise a hardware adapter is preferred,
    then the software one (lavapipe). Raises NoAdapterError when there is none, or when the
    requested name matches none.
    """
    if name is None:
        name = os.environ.get(ADAPTER_ENV) or None
    adapters = enumerate_adapters()
    if not adapters:
        raise NoAdapterError(NO_ADAPTER_HINT)
    if name:
        wanted = name.lower()
        for adapter in adapters:
            info = adapter.info
            text = " ".join(
                str(info.get(k, "")) for k in ("device", "description", "vendor", "backend_type")
            ).lower()
            if wanted in text:
                return adapter
        names = ", ".join(describe_adapter(a) for a in adapters)
        raise NoAdapterError(f"no adapter matches {ADAPTER_ENV}={name!r}; available: {names}")
    return max(adapters, key=_rank)


def create_device(adapter=None, *, default_limits: bool = False):
    """A new device on ``adapter`` (the project's choice when None).

    With ``default_limits`` the device gets WebGPU's default limits and no optional features:
    the tests run every pipeline on such a device to prove the shaders are portable.
    """
    adapter = adapter or choose_adapter()
    if default_limits:
        # wgpu-py fills limits left out with the adapter's: name every default explicitly.
        return adapter.request_device_sync(
            required_features=[], required_limits=dict(WEBGPU_DEFAULT_LIMITS)
        )
    # wgpu-py grants the adapter's value for every limit left out: start from WebGPU's
    # defaults, so a shader that oversteps them fails here too, and raise only buffer sizes.
    limits = dict(WEBGPU_DEFAULT_LIMITS)
    for key in RAISED_LIMITS:
        value = adapter.limits.get(key)
        if value and value > limits[key]:
            limits[key] = value
    for key in ("min-uniform-buffer-offset-alignment", "min-storage-buffer-offset-alignment"):
        # An alignment is a minimum: the adapter's may be stricter than the default.
        limits[key] = max(limits[key], adapter.limits.get(key, 0))
    features = [f for f in OPTIONAL_FEATURES if f in adapter.features]
    return adapter.request_device_sync(required_features=features, required_limits=limits)


_shared_device = None


def get_device():
    """The process-wide shared device (created on first use)."""
    global _shared_device
    if _shared_device is None:
        _shared_device = create_device()
    return _shared_device


def device_adapter_info(device) -> dict:
    """The adapter info of a device (wgpu-py keeps it on the device)."""
    return dict(getattr(device, "adapter_info", None) or {})


# --------------------------------------------------------------------------------------------
# Shaders


def shader_dir() -> Path:
    """Where the .wgsl files are: the checkout's top-level wgsl/, or the installed copy."""
    package = Path(__file__).resolve().parent.parent
    for candidate in (package.parent / "wgsl", package / "wgsl"):
        if (candidate / "sim" / "common.wgsl").is_file():
            return candidate
    raise FileNotFoundError(f"WGSL shader folder not found next to {package}")


_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')


class ShaderError(RuntimeError):
    """A WGSL file failed to compile; the message names the file and line."""


@dataclass
class ShaderSource:
    """A shader after include expansion, with a map from its lines to (file, line)."""

    name: str
    code: str
    line_map: list[tuple[str, int]]

    def locate(self, line: int) -> tuple[str, int]:
        """(file, line) of line ``line`` (1-based) of the expanded code."""
        if 1 <= line <= len(self.line_map):
            return self.line_map[line - 1]
        return (self.name, line)


def load_source(name: str, root: Path | None = None) -> ShaderSource:
    """Read ``name`` (relative to the shader folder) and expand ``#include "file"`` lines.

    Includes are relative to the shader folder and each file is included once (later includes
    of the same file are dropped), so shared structs are defined a single time.
    """
    root = root or shader_dir()
    lines: list[str] = []
    line_map: list[tuple[str, int]] = []
    seen: set[str] = set()

    def expand(rel: str, stack: tuple[str, ...]) -> None:
        if rel in stack:
            raise ShaderError(f"{rel}: include cycle through {' -> '.join(stack)}")
        if rel in seen:
            return
        seen.add(rel)
        path = root / rel
        if not path.is_file():
            where = f" (included from {stack[-1]})" if stack else ""
            raise ShaderError(f"{rel}: shader file not found{where}")
        for number, text in enumerate(path.read_text().splitlines(), start=1):
            match = _INCLUDE.match(text)
            if match:
                expand(match.group(1), (*stack, rel))
            else:
                lines.append(text)
                line_map.append((rel, number))

    expand(name, ())
    return ShaderSource(name, "\n".join(lines) + "\n", line_map)


_WGSL_POS = re.compile(r"wgsl:(\d+):(\d+)")


def _rewrite_error(source: ShaderSource, message: str) -> str:
    def repl(match: re.Match) -> str:
        file, line = source.locate(int(match.group(1)))
        return f"{file}:{line}:{match.group(2)}"

    first = None
    match = _WGSL_POS.search(message)
    if match:
        file, line = source.locate(int(match.group(1)))
        first = f"{file}:{line}"
    body = _WGSL_POS.sub(repl, message)
    # naga prints the offending line numbers of the expanded source in its gutter; they are
    # left as they are, the header above names the real file and line.
    head = f"WGSL error in {first or source.name}"
    return f"{head}\n{body}"


_module_cache: dict[tuple[int, str], object] = {}


def shader_module(device, name: str):
    """The compiled shader module for ``name``, cached per device."""
    key = (id(device), name)
    module = _module_cache.get(key)
    if module is None:
        source = load_source(name)
        try:
            module = device.create_shader_module(label=name, code=source.code)
        except wgpu.GPUError as exc:
            raise ShaderError(_rewrite_error(source, str(exc))) from None
        _module_cache[key] = module
    return module


_pipeline_cache: dict[tuple, object] = {}


def compute_pipeline(device, name: str, entry_point: str, constants: dict | None = None):
    """A compute pipeline (auto layout) for ``entry_point`` of shader file ``name``.

    ``constants`` are WGSL override constants. Pipelines are cached by device, file, entry
    point and constants, so creating one per frame costs a dictionary lookup.
    """
    const_key = tuple(sorted((constants or {}).items()))
    key = (id(device), name, entry_point, const_key)
    pipeline = _pipeline_cache.get(key)
    if pipeline is None:
        stage = {"module": shader_module(device, name), "entry_point": entry_point}
        if constants:
            stage["constants"] = {k: float(v) for k, v in constants.items()}
        try:
            pipeline = device.create_compute_pipeline(
                label=f"{name}:{entry_point}", layout="auto", compute=stage
            )
        except wgpu.GPUError as exc:
            raise ShaderError(f"{name}:{entry_point}: {exc}") from None
        _pipeline_cache[key] = pipeline
    return pipeline


def bind_group(device, pipeline, group: int, buffers: dict[int, object]):
    """A bind group for ``pipeline``'s group ``group``.

    ``buffers`` maps binding -> buffer, (buffer, offset, size), or a ready resource dict."""
    entries = []
    for binding, res in sorted(buffers.items()):
        if isinstance(res, tuple):
            buf, offset, size = res
            resource = {"buffer": buf, "offset": offset, "size": size}
        elif isinstance(res, wgpu.GPUBuffer):
            resource = {"buffer": res, "offset": 0, "size": res.size}
        else:
            resource = res
        entries.append({"binding": binding, "resource": resource})
    return device.create_bind_group(layout=pipeline.get_bind_group_layout(group), entries=entries)


def sync(device) -> None:
    """Wait for all submitted work: a tiny read_buffer, since
    ``queue.on_submitted_work_done_sync`` is broken in wgpu 0.32.0."""
    buf = _sync_buffers.get(id(device))
    if buf is None:
        usage = wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST
        buf = device.create_buffer(size=16, usage=usage)
        _sync_buffers[id(device)] = buf
    device.queue.read_buffer(buf, 0, 4)


_sync_buffers: dict[int, object] = {}


# --------------------------------------------------------------------------------------------
# Timing


class PassRecorder:
    """The compute work of one command encoder: consecutive dispatches share a compute pass
    (WebGPU orders the dispatches of a pass as it orders passes, each dispatch being a usage
    scope of its own), which saves a pass's begin and end per dispatch: Python calls and
    wgpu's tracking (with the simulation's cached uniforms, a step's encode went from 0.86 to
    0.56 ms on lavapipe at 15 dispatches). Under a
    :class:`PassTimer` each dispatch gets a pass of its own, for its timestamps. Buffer clears
    and copies end the open pass (they are encoder commands); :meth:`close` ends it before
    the encoder is finished or used directly.
    """

    def __init__(self, encoder, timer: PassTimer | None = None):
        self.encoder, self.timer = encoder, timer
        self._open = None

    def dispatch(self, label: str, pipeline, bind_group, groups=None, indirect=None) -> None:
        """``groups`` (x, y, z) workgroups, or ``indirect`` (buffer, byte offset)."""
        if self.timer is not None:
            cpass = self.timer.compute_pass(self.encoder, label)
        else:
            if self._open is None:
                self._open = self.encoder.begin_compute_pass(label=label)
            cpass = self._open
        cpass.set_pipeline(pipeline)
        cpass.set_bind_group(0, bind_group)
        if indirect is not None:
            cpass.dispatch_workgroups_indirect(*indirect)
        else:
            cpass.dispatch_workgroups(*groups)
        if self.timer is not None:
            cpass.end()

    def clear_buffer(self, buffer, offset: int = 0, size: int | None = None) -> None:
        self.close()
        self.encoder.clear_buffer(buffer, offset, size)

    def copy_buffer_to_buffer(self, source, source_offset: int, destination,
                              destination_offset: int, size: int) -> None:
        self.close()
        self.encoder.copy_buffer_to_buffer(source, source_offset, destination,
                                           destination_offset, size)

    def close(self) -> None:
        if self._open is not None:
            self._open.end()
            self._open = None


class PassTimer:
    """GPU time per compute pass.

    With the ``timestamp-query`` feature each pass named through :meth:`compute_pass` gets a
    begin and end timestamp; :meth:`read` returns milliseconds per name (summed when a name
    repeats). Without the feature it measures the wall clock of the whole submission and
    reports it under the name ``"total"`` (``gpu`` is False then).
    """

    def __init__(self, device, max_passes: int = 256):
        self.device = device
        self.max_passes = max_passes
        self.gpu = "timestamp-query" in device.features
        self._names: list[str] = []
        self._t0 = 0.0
        if self.gpu:
            self._query = device.create_query_set(type="timestamp", count=2 * max_passes)
            self._resolve = device.create_buffer(
                size=16 * max_passes,
                usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC,
            )

    def begin(self) -> None:
        """Start a new measurement (forget the passes of the last one)."""
        self._names = []
        self._t0 = time.perf_counter()

    def timestamp_writes(self, name: str) -> dict | None:
        """The ``timestamp_writes`` of the next pass, timed under ``name``; None when the
        adapter has no timestamps or the query set is full."""
        if not self.gpu or len(self._names) >= self.max_passes:
            return None
        index = len(self._names)
        self._names.append(name)
        return {
            "query_set": self._query,
            "beginning_of_pass_write_index": 2 * index,
            "end_of_pass_write_index": 2 * index + 1,
        }

    def compute_pass(self, encoder, name: str):
        """Begin a compute pass on ``encoder`` that is timed under ``name``."""
        writes = self.timestamp_writes(name)
        if writes is None:
            return encoder.begin_compute_pass(label=name)
        return encoder.begin_compute_pass(label=name, timestamp_writes=writes)

    def resolve(self, encoder) -> None:
        """Record the copy of the timestamps; call after the last timed pass."""
        if self.gpu and self._names:
            encoder.resolve_query_set(self._query, 0, 2 * len(self._names), self._resolve, 0)

    def read(self) -> dict[str, float]:
        """Milliseconds per pass name (waits for the GPU)."""
        if not self.gpu or not self._names:
            sync(self.device)
            return {"total": (time.perf_counter() - self._t0) * 1e3}
        raw = self.device.queue.read_buffer(self._resolve, 0, 16 * len(self._names))
        stamps = np.frombuffer(raw, dtype=np.uint64).reshape(-1, 2).astype(np.float64)
        # wgpu reports timestamps in nanoseconds (lavapipe included).
        period_ns = 1.0
        out: dict[str, float] = {}
        for name, (t_begin, t_end) in zip(self._names, stamps):
            out[name] = out.get(name, 0.0) + max(t_end - t_begin, 0.0) * period_ns * 1e-6
        return out


def storage_buffer(device, size: int, *, label: str = "", extra_usage: int = 0):
    """A storage buffer of ``size`` bytes (at least 16) that can be copied to and from."""
    usage = (
        wgpu.BufferUsage.STORAGE
        | wgpu.BufferUsage.COPY_SRC
        | wgpu.BufferUsage.COPY_DST
        | extra_usage
    )
    return device.create_buffer(label=label, size=max(16, int(size)), usage=usage)


def upload(device, data, *, label: str = "", extra_usage: int = 0):
    """A storage buffer holding ``data`` (a numpy array or bytes)."""
    raw = data.tobytes() if isinstance(data, np.ndarray) else bytes(data)
    buf = storage_buffer(device, max(len(raw), 16), label=label, extra_usage=extra_usage)
    if raw:
        device.queue.write_buffer(buf, 0, raw)
    return buf


def download(device, buffer, dtype, count: int | None = None, offset: int = 0) -> np.ndarray:
    """Read ``count`` elements of ``dtype`` from ``buffer`` at byte ``offset`` (waits)."""
    dtype = np.dtype(dtype)
    if count is None:
        count = (buffer.size - offset) // dtype.itemsize
    if count == 0:
        return np.zeros(0, dtype)
    raw = device.queue.read_buffer(buffer, offset, count * dtype.itemsize)
    return np.frombuffer(raw, dtype=dtype, count=count).copy()
