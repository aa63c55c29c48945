"""Shared fixtures: one GPU device for the whole run, on whatever adapter is there.

Environment:
- PYWGSMOKE_EXPECT_ADAPTER=text: fail (not skip) unless the chosen adapter's name contains
  text. CI sets it to "llvmpipe" so a suite cannot pass by silently skipping the GPU tests.
"""

import os
import tempfile

import pytest

os.environ.setdefault("RENDERCANVAS_FORCE_OFFSCREEN", "1")
if not os.environ.get("XDG_RUNTIME_DIR"):
    _xdg = tempfile.mkdtemp(prefix="xdg-")
    os.chmod(_xdg, 0o700)
    os.environ["XDG_RUNTIME_DIR"] = _xdg


@pytest.fixture(scope="session")
def device():
    from pywgsmoke import gpu

    try:
        dev = gpu.get_device()
    except gpu.NoAdapterError as exc:
        if os.environ.get("PYWGSMOKE_EXPECT_ADAPTER"):
            pytest.fail(str(exc))
        pytest.skip(str(exc))
    return dev


@pytest.fixture(scope="session")
def default_limits_device():
    """A device with WebGPU's default limits and no optional features."""
    from pywgsmoke import gpu

    try:
        return gpu.create_device(default_limits=True)
    except gpu.NoAdapterError as exc:
        pytest.skip(str(exc))
