"""The prefix scan against numpy on awkward lengths."""

import numpy as np
import pytest

from pywgsmoke.gpu import load_source
from pywgsmoke.gpu.scan import BLOCK, exclusive_scan, level_sizes


def test_level_sizes():
    assert BLOCK == 1024
    assert level_sizes(1) == [1]
    assert level_sizes(1024) == [1024]
    assert level_sizes(1025) == [1025, 2]
    assert level_sizes(1024 * 1024 + 1) == [1048577, 1025, 2]


def test_block_matches_the_shader():
    code = load_source("scan.wgsl").code
    assert f"SCAN_BLOCK: u32 = {BLOCK}u" in code


@pytest.mark.parametrize("n", [1, 2, 3, 15, 16, 17, 1023, 1024, 1025, 4097, 1048575,
                               1048577, 1100007])
def test_scan_matches_cumsum(device, n):
    rng = np.random.default_rng(n)
    values = rng.integers(0, 20, n).astype(np.uint32)
    out, total = exclusive_scan(values, device)
    expected = np.concatenate([[0], np.cumsum(values, dtype=np.uint64)[:-1]]).astype(np.uint32)
    np.testing.assert_array_equal(out, expected)
    assert total == int(values.sum())


def test_scan_of_empty_and_bad_input(device):
    out, total = exclusive_scan(np.zeros(0, np.uint32), device)
    assert len(out) == 0 and total == 0
    with pytest.raises(ValueError, match="uint32"):
        exclusive_scan(np.zeros(4, np.int64), device)


def test_a_scan_over_the_first_n_read_on_the_gpu(device):
    # Made for 1,100,007 elements (three levels); then over the first n of them, n read from a
    # GPU buffer each time: the first n scanned, the total theirs, the rest left as it was.
    from pywgsmoke import gpu
    from pywgsmoke.gpu.scan import PrefixScan

    length = 1_100_007
    values = np.random.default_rng(5).integers(0, 20, length).astype(np.uint32)
    src = gpu.upload(device, values)
    dst = gpu.upload(device, np.full(length, 7, np.uint32))
    count = gpu.storage_buffer(device, 16)
    scan = PrefixScan(device, length, src, dst)
    for n in (5000, 1, 1025, 1_048_577, length, 300):
        device.queue.write_buffer(count, 4, np.uint32(n).tobytes())
        encoder = device.create_command_encoder()
        recorder = gpu.PassRecorder(encoder)
        scan.count_from(recorder, count, 4)
        scan.encode(recorder)
        recorder.close()
        device.queue.submit([encoder.finish()])
        out = gpu.download(device, dst, np.uint32, length)
        want = np.concatenate([[0], np.cumsum(values[:n], dtype=np.uint64)[:-1]])
        np.testing.assert_array_equal(out[:n], want.astype(np.uint32))
        buf, offset = scan.total
        assert int(gpu.download(device, buf, np.uint32, 1, offset)[0]) == int(values[:n].sum())
        if n == 5000:
            assert (out[n:] == 7).all()  # nothing past the first n written
