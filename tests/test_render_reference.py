"""Reference images: fixed states rendered and compared with tests/reference/*.png.

Compared only on lavapipe (llvmpipe), where the references were taken; elsewhere these skip
and tests/test_render.py's property tests carry the weight. A pixel differs when a channel is
off by more than ``references.ATOL``; a comparison fails when more than ``MAX_FRACTION`` of
the pixels differ, and writes ``tests/output/<name>_{actual,expected,diff}.png`` (the diff
magnified x2, red where pixels differ). Regenerate with ``tools/update_references.py``.
"""

import os
from pathlib import Path

import numpy as np
import pytest
import references

OUTPUT = Path(__file__).resolve().parent / "output"
STATES = references.states()


@pytest.fixture(scope="module")
def lavapipe(device):
    if not references.is_lavapipe(device):
        pytest.skip("reference images are compared on lavapipe only")
    return device


def _imageio():
    # Where CI pins the adapter, a missing imageio must not turn the comparisons into skips.
    if os.environ.get("PYWGSMOKE_EXPECT_ADAPTER"):
        import imageio.v3 as iio

        return iio
    return pytest.importorskip("imageio.v3")


@pytest.mark.parametrize("name", sorted(STATES))
def test_reference_image(lavapipe, name):
    iio = _imageio()
    path = references.REFERENCE_DIR / f"{name}.png"
    assert path.is_file(), f"missing {path}: run tools/update_references.py"
    expected = iio.imread(path)
    # A reference must be a picture, not a blank that anything near-blank would match.
    assert expected[..., :3].std() > 10.0
    actual = references.render_state(lavapipe, STATES[name])
    ok, fraction, diff = references.compare_images(actual, expected)
    if not ok:
        OUTPUT.mkdir(exist_ok=True)
        iio.imwrite(OUTPUT / f"{name}_actual.png", actual)
        iio.imwrite(OUTPUT / f"{name}_expected.png", expected)
        iio.imwrite(OUTPUT / f"{name}_diff.png", np.repeat(np.repeat(diff, 2, 0), 2, 1))
    assert ok, (f"{name}: {fraction:.2%} of pixels differ by more than {references.ATOL} "
                f"(allowed {references.MAX_FRACTION:.2%}); see {OUTPUT}")


def test_comparison_can_fail():
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (144, 256, 4), dtype=np.uint8)
    assert references.compare_images(img, img)[0]
    black = np.zeros_like(img)
    ok, fraction, diff = references.compare_images(black, img)
    assert not ok and fraction > 0.9 and diff.shape == (144, 256, 3)
    nudged = img.astype(int)
    nudged[:2, :2, 0] = (nudged[:2, :2, 0] + 128) % 256  # 4 pixels of 36864: within bounds
    assert references.compare_images(nudged.astype(np.uint8), img)[0]
    assert not references.compare_images(img[:, :100], img)[0]


def test_states_differ_from_each_other(lavapipe):
    iio = _imageio()
    images = [iio.imread(references.REFERENCE_DIR / f"{n}.png") for n in sorted(STATES)]
    for i in range(len(images)):
        for j in range(i + 1, len(images)):
            assert not references.compare_images(images[i], images[j])[0]
