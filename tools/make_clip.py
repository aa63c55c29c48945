"""README's looping clip of the default scene (docs/images/smoke.webp).

    .venv/bin/python tools/make_clip.py [--start 6] [--seconds 4] [--fps 15] [--size 640x360]

Renders ``--seconds`` plus one second of the default scene from ``--start`` with
``pywgsmoke render`` into PNG frames, then writes an animated WebP that loops without a jump:
its last second is cross-faded into its first (a plume has no period of its own). Look at the
frames before committing the clip.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--start", type=float, default=6.0, help="simulated seconds first (6)")
    parser.add_argument("--seconds", type=float, default=4.0, help="clip length, s (4)")
    parser.add_argument("--fps", type=float, default=15.0, help="frames a second (15)")
    parser.add_argument("--size", default="640x360", help="WIDTHxHEIGHT (640x360)")
    parser.add_argument("--output", default=str(ROOT / "docs" / "images" / "smoke.webp"))
    parser.add_argument("--quality", type=int, default=None,
                        help="lossy WebP of this quality (default: lossless)")
    args = parser.parse_args(argv)

    import numpy as np
    from PIL import Image

    blend = int(round(args.fps))  # one second cross-faded into the start
    count = int(round(args.seconds * args.fps))
    with tempfile.TemporaryDirectory(prefix="clip-") as tmp:
        pattern = str(Path(tmp) / "frame_%04d.png")
        command = [sys.executable, "-m", "pywgsmoke", "render", "--frames", str(count + blend),
                   "--fps", str(args.fps), "--start", str(args.start), "--size", args.size,
                   "--output", pattern]
        print(" ".join(command[1:]))
        subprocess.run(command, check=True)
        frames = [np.asarray(Image.open(p).convert("RGB"), np.float64)
                  for p in sorted(Path(tmp).glob("frame_*.png"))]
    if len(frames) != count + blend:
        print(f"expected {count + blend} frames, got {len(frames)}", file=sys.stderr)
        return 1
    loop = frames[:count]
    for i in range(blend):
        # Frame i takes on frame count + i's picture more the nearer it is to the start, so
        # the last frame of the loop runs on into the first.
        w = (i + 1) / (blend + 1)
        loop[i] = w * frames[i] + (1.0 - w) * frames[count + i]
    images = [Image.fromarray(np.round(f).astype(np.uint8)) for f in loop]
    out = Path(args.output)
    # Lossless by default: a lossy encoder's keyframes every few frames changed the whole
    # picture's artefacts at once, a flicker the frames themselves do not have; lossy, the
    # first frame is the only keyframe.
    options = dict(lossless=True) if args.quality is None else dict(
        quality=args.quality, kmin=len(images), kmax=len(images) + 1)
    images[0].save(out, save_all=True, append_images=images[1:], loop=0,
                   duration=int(round(1000.0 / args.fps)), method=6, **options)
    print(f"wrote {out}: {len(images)} frames, {out.stat().st_size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
