"""The prefix scan against numpy on awkward lengths."""

import numpy as np
import pytest

from pywgsmoke.scan import exclusive_scan, level_sizes


def test_level_sizes():
    assert level_sizes(1) == [1]
    assert level_sizes(512) == [512]
    assert level_sizes(513) == [513, 2]
    assert level_sizes(512 * 512 + 1) == [262145, 513, 2]


@pytest.mark.parametrize("n", [1, 2, 3, 255, 511, 512, 513, 1024, 1025, 4097, 262143,
                               262145, 300007])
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
