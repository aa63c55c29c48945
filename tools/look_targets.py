"""The look's figures of a rendered frame, read from its matte (``pywgsmoke render --matte``).

    .venv/bin/pywgsmoke render --frames 1 --start 8 --size 960x540 --matte --output shot.png
    .venv/bin/python tools/look_targets.py shot.png [--smoke 0.3] [--json]

Reads ``shot.png`` and ``shot_matte.png`` and prints, over the smoke (matte above ``--smoke``):

- the silhouette's edge width: the pixels where the matte is between 0.1 and 0.9, per pixel of
  the 0.5 contour's length (px; a soft edge of w px has about w);
- the pixel-scale detail: the rms of luma around its 3x3 mean inside the smoke;
- the smoke's luma percentiles (5th, 50th, 95th) and the share at 235 or more;
- the dense core's luma (matte above 0.9) over the mid-density's (0.5 to 0.8);
- the detached blobs (connected parts of the smoke other than the largest, 20 px or more) with
  their circularity 4 pi area / perimeter^2 (1 for a disc);
- the smoke's share of the frame.

Luma is Rec. 709's of the 8-bit sRGB values. Each figure is printed beside the default shot's
target (``TARGETS``, at 960 x 540 after 8 s) and whether it meets it.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import deque
from pathlib import Path

import numpy as np

#: Parts of the smoke smaller than this (px) are not counted as blobs.
MIN_BLOB = 20


def luma(rgb: np.ndarray) -> np.ndarray:
    rgb = np.asarray(rgb, np.float64)
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]


def boundary_length(mask: np.ndarray) -> int:
    """Pixel edges between ``mask`` and not (the image's border counts as outside)."""
    padded = np.pad(mask, 1)
    return int((padded[1:, :] != padded[:-1, :]).sum() + (padded[:, 1:] != padded[:, :-1]).sum())


def components(mask: np.ndarray) -> list[np.ndarray]:
    """The 4-connected parts of ``mask``, each as a boolean mask, largest first."""
    label = np.zeros(mask.shape, np.int32)
    parts = []
    h, w = mask.shape
    for start in zip(*np.nonzero(mask)):
        if label[start]:
            continue
        n = len(parts) + 1
        label[start] = n
        queue, size = deque([start]), 0
        while queue:
            y, x = queue.popleft()
            size += 1
            for ny, nx in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
                if 0 <= ny < h and 0 <= nx < w and mask[ny, nx] and not label[ny, nx]:
                    label[ny, nx] = n
                    queue.append((ny, nx))
        parts.append(size)
    order = np.argsort(parts)[::-1]
    return [label == k + 1 for k in order]


def local_rms(values: np.ndarray, inside: np.ndarray) -> float:
    """rms of ``values`` around their 3x3 mean, over the pixels ``inside`` whose 3x3 window is
    inside too."""
    v = np.pad(values, 1, mode="edge")
    m = np.pad(inside, 1)
    h, w = values.shape
    windows = [v[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)]
    whole = np.logical_and.reduce([m[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)])
    if not whole.any():
        return float("nan")
    mean = sum(windows) / 9.0
    return float(np.sqrt(((values - mean)[whole] ** 2).mean()))


def measure(rgb: np.ndarray, matte: np.ndarray, smoke: float = 0.3) -> dict:
    """The figures of a frame (H x W x 3 uint8) and its matte (H x W, 0 to 1)."""
    y = luma(rgb[..., :3])
    inside = matte > smoke
    contour = boundary_length(matte > 0.5)
    transition = int(((matte > 0.1) & (matte < 0.9)).sum())
    core, mid = matte > 0.9, (matte >= 0.5) & (matte <= 0.8)
    blobs = []
    if inside.any():
        for part in components(inside)[1:]:
            area = int(part.sum())
            if area >= MIN_BLOB:
                # A pixel outline's edges run along x and y only: on average 4 / pi times the
                # length of the curve they follow.
                perimeter = boundary_length(part) * math.pi / 4
                blobs.append({"area": area, "circularity": 4 * math.pi * area / perimeter**2})
    smoke_luma = y[inside]
    return {
        "smoke_share": float(inside.mean()),
        # The contour's pixel edges are 4 / pi times its length (below).
        "edge_width_px": transition / (contour * math.pi / 4) if contour else float("nan"),
        "local_rms": local_rms(y, inside),
        "luma_percentiles": [float(np.percentile(smoke_luma, q)) for q in (5, 50, 95)]
        if inside.any() else [],
        "share_at_235": float((smoke_luma >= 235).mean()) if inside.any() else float("nan"),
        "core_over_mid": float(y[core].mean() / y[mid].mean()) if core.any() and mid.any()
        else float("nan"),
        "blobs": blobs,
    }


#: The default shot's look targets: figure -> (comparison, bound, in words).
TARGETS = {
    "edge_width_px": ("<=", 8.0, "edge width px"),
    "local_rms": (">=", 2.5, "luma rms around its 3x3 mean"),
    "luma_p5": ("<=", 90.0, "luma 5th percentile"),
    "share_at_235": ("<=", 0.01, "share at luma 235 or more"),
    "core_over_mid": ("<=", 0.75, "dense core over mid-density luma"),
    "round_blobs": ("<=", 0, "detached blobs of circularity > 0.7"),
    "smoke_share": (">=", 0.15, "smoke share of the frame"),
}


def check(m: dict) -> list[tuple[str, float, str, float, bool]]:
    """(words, value, comparison, bound, met) for each of TARGETS, from :func:`measure`."""
    values = dict(m)
    values["luma_p5"] = m["luma_percentiles"][0] if m["luma_percentiles"] else float("nan")
    values["round_blobs"] = sum(b["circularity"] > 0.7 for b in m["blobs"])
    out = []
    for key, (op, bound, words) in TARGETS.items():
        v = float(values[key])
        met = v <= bound if op == "<=" else v >= bound
        out.append((words, v, op, bound, bool(met)))
    return out


def read(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """A frame and its matte (``NAME_matte.png`` beside ``NAME.png``) as arrays."""
    from PIL import Image

    matte_path = path.with_name(f"{path.stem}_matte{path.suffix}")
    for p in (path, matte_path):
        if not p.is_file():
            raise SystemExit(f"look_targets: {p}: not found (pywgsmoke render --matte writes "
                             "both)")
    with Image.open(path) as im:
        rgb = np.asarray(im.convert("RGB"))
    with Image.open(matte_path) as im:
        matte = np.asarray(im).astype(np.float64) / 65535.0
    if matte.shape != rgb.shape[:2]:
        raise SystemExit(f"look_targets: {matte_path}: {matte.shape[1]}x{matte.shape[0]}, "
                         f"the frame is {rgb.shape[1]}x{rgb.shape[0]}")
    return rgb, matte


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("frame", type=Path, help="NAME.png, with NAME_matte.png beside it")
    parser.add_argument("--smoke", type=float, default=0.3,
                        help="matte above which a pixel is smoke (default 0.3)")
    parser.add_argument("--json", action="store_true", help="one JSON object")
    args = parser.parse_args(argv)
    if not 0.0 < args.smoke < 1.0:
        parser.error(f"--smoke={args.smoke}: allowed range (0, 1)")
    m = measure(*read(args.frame), smoke=args.smoke)
    if args.json:
        print(json.dumps(m))
        return 0
    p = m["luma_percentiles"]
    print(f"{args.frame}: smoke (matte > {args.smoke:g}) {100 * m['smoke_share']:.1f} % of "
          "the frame")
    print(f"  edge width {m['edge_width_px']:.1f} px; luma rms around its 3x3 mean "
          f"{m['local_rms']:.2f}")
    if p:
        print(f"  luma 5th/50th/95th {p[0]:.0f}/{p[1]:.0f}/{p[2]:.0f}; at 235 or more "
              f"{100 * m['share_at_235']:.1f} %; dense core over mid-density "
              f"{m['core_over_mid']:.2f}")
    round_ = [b for b in m["blobs"] if b["circularity"] > 0.7]
    print(f"  detached blobs: {len(m['blobs'])} ({len(round_)} with circularity > 0.7)")
    print("  the default shot's targets:")
    for words, value, op, bound, met in check(m):
        print(f"    {words}: {value:.3g} {op} {bound:g}: {'met' if met else 'missed'}")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
