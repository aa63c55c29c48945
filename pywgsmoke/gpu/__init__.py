"""The GPU layer: adapter and device choice (:mod:`.device`), shader loading with includes
(:mod:`.shaders`), one cache for modules and pipelines and one bind-group helper
(:mod:`.pipelines`), the pass recorder (:mod:`.recorder`), timers (:mod:`.timing`) and
buffers (:mod:`.buffers`).

The simulation and the renderer ask for pipelines by file and entry point; nothing else in
the package talks to wgpu about which GPU or how shaders are built.
"""

from .buffers import download, storage_buffer, upload
from .device import (
    ADAPTER_ENV,
    NO_ADAPTER_HINT,
    OPTIONAL_FEATURES,
    RAISED_LIMITS,
    WEBGPU_DEFAULT_LIMITS,
    NoAdapterError,
    choose_adapter,
    create_device,
    describe_adapter,
    device_adapter_info,
    enumerate_adapters,
    get_device,
    sync,
)
from .pipelines import bind_group, cached, compute_pipeline, render_pipeline, shader_module
from .recorder import PassRecorder
from .shaders import ShaderError, ShaderSource, load_source, shader_dir
from .timing import FrameTimer, PassTimer, begin_render_pass

__all__ = [
    "ADAPTER_ENV", "NO_ADAPTER_HINT", "OPTIONAL_FEATURES", "RAISED_LIMITS",
    "WEBGPU_DEFAULT_LIMITS", "FrameTimer", "NoAdapterError", "PassRecorder", "PassTimer",
    "ShaderError", "ShaderSource", "begin_render_pass", "bind_group", "cached",
    "choose_adapter", "compute_pipeline", "create_device", "describe_adapter",
    "device_adapter_info", "download", "enumerate_adapters", "get_device", "load_source",
    "render_pipeline", "shader_dir", "shader_module", "storage_buffer", "sync", "upload",
]
