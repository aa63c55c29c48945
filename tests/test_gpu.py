"""The GPU context: adapter choice, shader loading with includes, error locations, timing."""

import os

import numpy as np
import pytest

from pywgsmoke import gpu


def test_chosen_adapter_is_the_best_ranked_or_the_expected_one(device):
    chosen = gpu.choose_adapter()
    name = gpu.describe_adapter(chosen)
    expected = os.environ.get("PYWGSMOKE_EXPECT_ADAPTER")
    if expected:
        assert expected.lower() in name.lower(), f"adapter is {name}, expected {expected}"
    else:
        # Hardware before software, a native backend before GL (gpu.device._rank).
        ranks = [gpu.device._rank(a) for a in gpu.enumerate_adapters()]
        assert gpu.device._rank(chosen) == max(ranks)
    info = chosen.info
    assert info.get("adapter_type", "?") in name and info.get("backend_type", "?") in name


def test_unknown_adapter_name_is_a_clear_error():
    with pytest.raises(gpu.NoAdapterError, match="no adapter matches"):
        gpu.choose_adapter("no-such-adapter-xyz")


def test_default_limits_device_has_webgpu_defaults(default_limits_device):
    limits = default_limits_device.limits
    for key, value in gpu.WEBGPU_DEFAULT_LIMITS.items():
        assert limits[key] == value, key


def test_include_expansion_and_line_map(tmp_path):
    (tmp_path / "a.wgsl").write_text('// a\n#include "b.wgsl"\nfn fa() {}\n#include "b.wgsl"\n')
    (tmp_path / "b.wgsl").write_text("fn fb() {}\n")
    src = gpu.load_source("a.wgsl", root=tmp_path)
    assert src.code.count("fn fb()") == 1  # included once
    assert src.locate(2) == ("b.wgsl", 1)
    assert src.locate(3) == ("a.wgsl", 3)


def test_include_missing_file_names_it(tmp_path):
    (tmp_path / "a.wgsl").write_text('#include "nope.wgsl"\n')
    with pytest.raises(gpu.ShaderError, match="nope.wgsl.*included from a.wgsl"):
        gpu.load_source("a.wgsl", root=tmp_path)


def test_wgsl_error_names_file_and_line(device, tmp_path, monkeypatch):
    (tmp_path / "common.wgsl").write_text("const X: u32 = 1u;\n")
    bad = '#include "common.wgsl"\n\nfn f() -> f32 {\n  return 1.0\n}\n'
    (tmp_path / "bad.wgsl").write_text(bad)
    monkeypatch.setattr(gpu.shaders, "shader_dir", lambda: tmp_path)
    with pytest.raises(gpu.ShaderError) as info:
        gpu.shader_module(device, "bad.wgsl")
    assert "bad.wgsl:5" in str(info.value)  # the '}' after the missing ';'


def test_pass_timer_reports_each_pass(device):
    timer = gpu.PassTimer(device)
    buf = gpu.upload(device, np.arange(1024, dtype=np.uint32))
    pipeline = device.create_compute_pipeline(
        layout="auto",
        compute={
            "module": device.create_shader_module(
                code="@group(0) @binding(0) var<storage, read_write> a: array<u32>;\n"
                "@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) g: vec3<u32>)"
                " { a[g.x] = a[g.x] * 2u; }"
            ),
            "entry_point": "main",
        },
    )
    bg = gpu.bind_group(device, pipeline, {0: buf})
    timer.begin()
    enc = device.create_command_encoder()
    for name in ("one", "two", "one"):
        cp = timer.compute_pass(enc, name)
        cp.set_pipeline(pipeline)
        cp.set_bind_group(0, bg)
        cp.dispatch_workgroups(16)
        cp.end()
    timer.resolve(enc)
    device.queue.submit([enc.finish()])
    times = timer.read()
    # Timestamps where the adapter has them (lavapipe does), else the submission's wall clock.
    assert timer.gpu == ("timestamp-query" in device.features)
    assert set(times) == ({"one", "two"} if timer.gpu else {"total"})
    assert all(np.isfinite(v) and v >= 0 for v in times.values())
    assert sum(times.values()) > 0
    out = gpu.download(device, buf, np.uint32)
    np.testing.assert_array_equal(out, np.arange(1024, dtype=np.uint32) * 8)
