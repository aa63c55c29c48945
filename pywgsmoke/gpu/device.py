"""Which GPU: adapter choice, the device with the limits the project asks for, and the
wait for submitted work."""

from __future__ import annotations

import os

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
