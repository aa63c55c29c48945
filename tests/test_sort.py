"""The bitonic sort on the GPU: any length, awkward keys, counts on the GPU, float keys, bad
input. Every result is checked against numpy: ascending, and a permutation that maps back."""

import shutil
import struct

import numpy as np
import pytest
import wgpu

from pywgsmoke import gpu
from pywgsmoke.gpu.sort import (
    BitonicSorter,
    float_keys,
    float_keys_inverse,
    max_capacity,
    sort_pairs,
)

MAX = 0xFFFFFFFF


def random_keys(n, seed=0, high=2**32):
    rng = np.random.default_rng(seed)
    return rng.integers(0, high, n, dtype=np.uint64).astype(np.uint32)


def assert_sorted_pairs(keys_in, keys_out, values_out):
    """keys_out is keys_in ascending; values_out (which started as arange) is a permutation
    that carries each key with it."""
    n = keys_in.size
    assert keys_out.dtype == np.uint32 and values_out.dtype == np.uint32
    np.testing.assert_array_equal(keys_out, np.sort(keys_in))
    np.testing.assert_array_equal(np.sort(values_out), np.arange(n, dtype=np.uint32))
    np.testing.assert_array_equal(keys_in[values_out], keys_out)


def sort_checked(keys, device):
    values = np.arange(keys.size, dtype=np.uint32)
    keys_out, values_out = sort_pairs(keys, values, device=device)
    assert_sorted_pairs(keys, keys_out, values_out)


SIZES = [0, 1, 2, 3, 255, 256, 257, 511, 512, 513, 1023, 1024, 1025, 4097, 65537]


@pytest.mark.parametrize("n", SIZES)
def test_random_keys_any_length(device, n):
    sort_checked(random_keys(n, seed=n), device)


@pytest.mark.slow
def test_a_million_and_seven(device):
    sort_checked(random_keys((1 << 20) + 7, seed=7), device)


def key_kinds(n):
    rng = np.random.default_rng(n)
    with_max = random_keys(n, seed=n + 1)
    with_max[rng.integers(0, n, n // 5)] = MAX
    return {
        "few_distinct": rng.integers(0, 4, n).astype(np.uint32),
        "all_equal": np.full(n, 12345, np.uint32),
        "all_max": np.full(n, MAX, np.uint32),
        "sorted": np.sort(random_keys(n, seed=3)),
        "reversed": np.sort(random_keys(n, seed=4))[::-1].copy(),
        "with_max": with_max,
        "zeros_and_max": np.where(rng.random(n) < 0.5, 0, MAX).astype(np.uint32),
    }


@pytest.mark.parametrize("n", [1000, 4097, 40000])
@pytest.mark.parametrize(
    "kind",
    ["few_distinct", "all_equal", "all_max", "sorted", "reversed", "with_max", "zeros_and_max"],
)
def test_key_kinds(device, n, kind):
    sort_checked(key_kinds(n)[kind], device)


def test_the_check_can_fail():
    keys = random_keys(100)
    values = np.arange(100, dtype=np.uint32)
    order = np.argsort(keys, kind="stable")
    assert_sorted_pairs(keys, keys[order], order.astype(np.uint32))
    with pytest.raises(AssertionError):
        assert_sorted_pairs(keys, np.sort(keys), values)  # values not carried along
    bad = keys[order].copy()
    bad[[10, 11]] = bad[[11, 10]]
    with pytest.raises(AssertionError):
        assert_sorted_pairs(keys, bad, order.astype(np.uint32))


# --------------------------------------------------------------------------------------------
# In-place sorts of GPU buffers


def run(device, sorter, keys_buf, values_buf, count):
    encoder = device.create_command_encoder()
    rec = gpu.PassRecorder(encoder)
    sorter.encode(rec, keys_buf, values_buf, count)
    rec.close()
    device.queue.submit([encoder.finish()])


def counter_buffer(device, count, byte_offset):
    """A storage buffer like the simulation's atomic counters, holding count at byte_offset."""
    words = np.full(160, 0xDEADBEEF, np.uint32)
    words[byte_offset // 4] = count
    return gpu.upload(device, words)


@pytest.mark.parametrize(
    ("capacity", "count", "byte_offset"),
    [
        (5000, 3001, 8),  # offset inside the first 256 bytes
        (5000, 4999, 300),  # offset past a 256-byte boundary: bound from 256
        (200000, 700, 4),  # tiny count in a big capacity: later stages skipped
        (70001, 70001, 0),  # the whole capacity
        (70001, 1, 0),
        (70001, 0, 12),
    ],
)
def test_count_from_a_gpu_counter_sorts_the_head_only(device, capacity, count, byte_offset):
    total = capacity + 77  # buffers longer than the capacity: the rest must stay too
    keys = random_keys(total, seed=count)
    values = np.arange(total, dtype=np.uint32)
    kbuf, vbuf = gpu.upload(device, keys), gpu.upload(device, values)
    sorter = BitonicSorter(device, capacity)
    run(device, sorter, kbuf, vbuf, (counter_buffer(device, count, byte_offset), byte_offset))
    keys_out = gpu.download(device, kbuf, np.uint32, total)
    values_out = gpu.download(device, vbuf, np.uint32, total)
    np.testing.assert_array_equal(keys_out[count:], keys[count:])
    np.testing.assert_array_equal(values_out[count:], values[count:])
    assert_sorted_pairs(keys[:count], keys_out[:count], values_out[:count])


def test_gpu_counter_above_the_capacity_is_clamped(device):
    capacity, total = 3000, 3500
    keys = random_keys(total, seed=5)
    kbuf, vbuf = gpu.upload(device, keys), gpu.upload(device, np.arange(total, dtype=np.uint32))
    sorter = BitonicSorter(device, capacity)
    run(device, sorter, kbuf, vbuf, (counter_buffer(device, 10**6, 16), 16))
    keys_out = gpu.download(device, kbuf, np.uint32, total)
    np.testing.assert_array_equal(keys_out[:capacity], np.sort(keys[:capacity]))
    np.testing.assert_array_equal(keys_out[capacity:], keys[capacity:])


def test_int_count_smaller_than_the_buffers(device):
    keys = random_keys(3000, seed=9)
    values = np.arange(3000, dtype=np.uint32)
    kbuf, vbuf = gpu.upload(device, keys), gpu.upload(device, values)
    run(device, BitonicSorter(device, 3000), kbuf, vbuf, 1500)
    keys_out = gpu.download(device, kbuf, np.uint32)[:3000]
    values_out = gpu.download(device, vbuf, np.uint32)[:3000]
    np.testing.assert_array_equal(keys_out[1500:], keys[1500:])
    np.testing.assert_array_equal(values_out[1500:], values[1500:])
    assert_sorted_pairs(keys[:1500], keys_out[:1500], values_out[:1500])


def test_one_sorter_two_buffer_pairs_and_cached_bind_groups(device):
    sorter = BitonicSorter(device, 9000)
    a, b = random_keys(9000, seed=1), random_keys(6000, seed=2)
    bufs_a = gpu.upload(device, a), gpu.upload(device, np.arange(9000, dtype=np.uint32))
    b_padded = np.concatenate([b, np.zeros(3000, np.uint32)])
    bufs_b = gpu.upload(device, b_padded), gpu.upload(device, np.arange(9000, dtype=np.uint32))
    counter = counter_buffer(device, 6000, 0)
    # two sorts with different int counts and a GPU count in one submission
    encoder = device.create_command_encoder()
    rec = gpu.PassRecorder(encoder)
    sorter.encode(rec, *bufs_a, 9000)
    sorter.encode(rec, *bufs_b, (counter, 0))
    sorter.encode(rec, *bufs_a, 4000)  # already sorted: must stay so
    rec.close()
    device.queue.submit([encoder.finish()])
    for bufs, keys in ((bufs_a, a), (bufs_b, b)):
        n = keys.size
        keys_out = gpu.download(device, bufs[0], np.uint32, n)
        values_out = gpu.download(device, bufs[1], np.uint32, n)
        assert_sorted_pairs(keys, keys_out, values_out)
    assert len(sorter._sort_groups) == 2
    assert len(sorter._prepare_groups) == 1


def test_sort_on_a_default_limits_device(default_limits_device):
    dev = default_limits_device
    sort_checked(random_keys(70001, seed=11), dev)
    keys = random_keys(5000, seed=12)
    kbuf, vbuf = gpu.upload(dev, keys), gpu.upload(dev, np.arange(5000, dtype=np.uint32))
    run(dev, BitonicSorter(dev, 5000), kbuf, vbuf, (counter_buffer(dev, 4097, 40), 40))
    keys_out = gpu.download(dev, kbuf, np.uint32, 5000)
    np.testing.assert_array_equal(keys_out[:4097], np.sort(keys[:4097]))
    np.testing.assert_array_equal(keys_out[4097:], keys[4097:])


def test_pass_timer_names(device):
    sorter = BitonicSorter(device, 4097)
    kbuf = gpu.upload(device, random_keys(4097))
    vbuf = gpu.upload(device, np.arange(4097, dtype=np.uint32))
    timer = gpu.PassTimer(device)
    timer.begin()
    encoder = device.create_command_encoder()
    rec = gpu.PassRecorder(encoder, timer)
    sorter.encode(rec, kbuf, vbuf, 4097)
    rec.close()
    timer.resolve(encoder)
    device.queue.submit([encoder.finish()])
    times = timer.read()
    if timer.gpu:
        assert set(times) == {"sort_local", "sort_global", "sort_local_inner"}
    assert all(t >= 0 for t in times.values())
    assert np.all(np.diff(gpu.download(device, kbuf, np.uint32, 4097).astype(np.int64)) >= 0)


# --------------------------------------------------------------------------------------------
# Bad input: ValueError naming the value and the limit, before anything reaches the GPU


def test_bad_arrays(device):
    k = np.zeros(10, np.uint32)
    with pytest.raises(ValueError, match="int64"):
        sort_pairs(np.zeros(10, np.int64), k, device=device)
    with pytest.raises(ValueError, match="float32"):
        sort_pairs(k, np.zeros(10, np.float32), device=device)
    with pytest.raises(ValueError, match="10 elements.*9"):
        sort_pairs(k, np.zeros(9, np.uint32), device=device)
    with pytest.raises(ValueError, match=r"1-D.*\(2, 5\)"):
        sort_pairs(k.reshape(2, 5), k.reshape(2, 5), device=device)
    with pytest.raises(ValueError, match="numpy array"):
        sort_pairs([1, 2], [0, 1], device=device)


def test_bad_capacity(device):
    limit = max_capacity(device)
    with pytest.raises(ValueError, match=f"capacity={limit + 1}.*{limit}"):
        BitonicSorter(device, limit + 1)
    with pytest.raises(ValueError, match="capacity=0.*1"):
        BitonicSorter(device, 0)
    with pytest.raises(ValueError, match="int"):
        BitonicSorter(device, 10.0)


def test_bad_counts_and_buffers(device):
    sorter = BitonicSorter(device, 1000)
    kbuf = gpu.storage_buffer(device, 4000)
    vbuf = gpu.storage_buffer(device, 4000)
    small = gpu.storage_buffer(device, 3996)
    encoder = device.create_command_encoder()
    rec = gpu.PassRecorder(encoder)
    with pytest.raises(ValueError, match="count=1001.*capacity=1000"):
        sorter.encode(rec, kbuf, vbuf, 1001)
    with pytest.raises(ValueError, match="count=-1.*1000"):
        sorter.encode(rec, kbuf, vbuf, -1)
    with pytest.raises(ValueError, match="int or"):
        sorter.encode(rec, kbuf, vbuf, True)
    with pytest.raises(ValueError, match="3996 bytes.*4000 bytes.*capacity=1000"):
        sorter.encode(rec, kbuf, small, 10)
    counter = gpu.storage_buffer(device, 64)
    with pytest.raises(ValueError, match="byte_offset=6.*multiple of 4"):
        sorter.encode(rec, kbuf, vbuf, (counter, 6))
    with pytest.raises(ValueError, match="byte_offset=64.*0 .. 60"):
        sorter.encode(rec, kbuf, vbuf, (counter, 64))
    uniform = device.create_buffer(size=64, usage=wgpu.BufferUsage.UNIFORM)
    with pytest.raises(ValueError, match="STORAGE"):
        sorter.encode(rec, kbuf, vbuf, (uniform, 0))
    with pytest.raises(ValueError, match="STORAGE"):
        sorter.encode(rec, uniform, vbuf, 10)
    rec.close()
    encoder.finish()  # nothing was recorded: finishing an empty encoder is fine


# --------------------------------------------------------------------------------------------
# Float keys


def special_floats():
    f = np.finfo(np.float32)
    ordered = [
        -np.inf, -f.max, -1e30, -1.5, -1.0, -f.tiny, -f.smallest_subnormal * 3,
        -f.smallest_subnormal, -0.0, 0.0, f.smallest_subnormal, f.smallest_subnormal * 3,
        f.tiny, 1e-30, 1.0, 1.5, 1e30, f.max, np.inf,
    ]
    return np.array(ordered, np.float32)


def test_float_keys_preserve_order_and_round_trip():
    a = special_floats()
    u = float_keys(a)
    assert u.dtype == np.uint32
    assert np.all(np.diff(u.astype(np.int64)) > 0)  # strictly ascending, -0.0 below +0.0
    assert int(u[9]) - int(u[8]) == 1  # -0.0 and +0.0 adjacent
    np.testing.assert_array_equal(float_keys_inverse(u).view(np.uint32), a.view(np.uint32))
    rng = np.random.default_rng(0)
    r = (rng.standard_normal(10000) * 10.0 ** rng.integers(-40, 38, 10000)).astype(np.float32)
    order = np.argsort(float_keys(r), kind="stable")
    np.testing.assert_array_equal(r[order], np.sort(r))
    np.testing.assert_array_equal(float_keys_inverse(float_keys(r)), r)


def test_float_keys_nan_on_top():
    nans = np.array([0x7FC00000, 0xFFC00000, 0x7F800001, 0xFFFFFFFF], np.uint32).view(np.float32)
    assert np.all(float_keys(nans) == MAX)
    assert float_keys(np.array([np.inf], np.float32))[0] < MAX
    assert np.isnan(float_keys_inverse(np.array([MAX], np.uint32))[0])


def test_float_keys_reject_other_dtypes():
    with pytest.raises(ValueError, match="float64"):
        float_keys(np.zeros(3))
    with pytest.raises(ValueError, match="int32"):
        float_keys_inverse(np.zeros(3, np.int32))


KEYS_TEST_SHADER = """
#include "sort_keys.wgsl"
@group(0) @binding(0) var<storage, read> x: array<f32>;
@group(0) @binding(1) var<storage, read_write> y: array<u32>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < arrayLength(&x)) {
        y[gid.x] = f32_to_sortable_u32(x[gid.x]);
    }
}
"""


def test_wgsl_float_keys_match_numpy(device, tmp_path):
    shutil.copy(gpu.shader_dir() / "sort_keys.wgsl", tmp_path / "sort_keys.wgsl")
    (tmp_path / "keys_test.wgsl").write_text(KEYS_TEST_SHADER)
    code = gpu.load_source("keys_test.wgsl", root=tmp_path).code
    module = device.create_shader_module(code=code)
    pipeline = device.create_compute_pipeline(
        layout="auto", compute={"module": module, "entry_point": "main"}
    )
    rng = np.random.default_rng(1)
    bits = np.concatenate([
        special_floats().view(np.uint32),
        np.array([0x7FC00000, 0xFFC00000, 0x7F800001, 0xFF800001, 0x00000001, 0x807FFFFF],
                 np.uint32),
        rng.integers(0, 2**32, 4000, dtype=np.uint64).astype(np.uint32),
    ])
    x = bits.view(np.float32)
    xbuf = gpu.upload(device, x)
    ybuf = gpu.storage_buffer(device, 4 * x.size)
    group = gpu.bind_group(device, pipeline, {0: (xbuf, 0, 4 * x.size), 1: ybuf})
    encoder = device.create_command_encoder()
    cpass = encoder.begin_compute_pass()
    cpass.set_pipeline(pipeline)
    cpass.set_bind_group(0, group)
    cpass.dispatch_workgroups(-(-x.size // 64))
    cpass.end()
    device.queue.submit([encoder.finish()])
    np.testing.assert_array_equal(gpu.download(device, ybuf, np.uint32, x.size), float_keys(x))


def test_struct_of_a_step_slot():
    from pywgsmoke.gpu.sort import plan

    s = plan(5000)[1]
    assert struct.unpack("<4I", s.slot()) == (1, s.stage, s.dist_log2, len(s.distances))
