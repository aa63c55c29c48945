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
