"""The gallery: one still of each example scene (docs/gallery/NAME.png), the stills in a grid
(docs/images/gallery.png, README's) and a short clip of each (docs/gallery/NAME.mp4), all by
``pywgsmoke render``.

    .venv/bin/python tools/gallery.py [NAME ...] [--no-clips] [--size 480x270]

Each example is shown at the moment it is for (MOMENTS: an explosion a second after its
burst, fog once it has spread). Look at the stills and the clips before committing them.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

#: example -> (simulated seconds of the still, of the clip's start); the clip lasts CLIP_S.
MOMENTS = {
    "default": (8.0, 5.0), "explosion": (1.5, 0.3), "fog": (8.0, 4.0),
    "campfire": (6.0, 3.0), "steam": (4.0, 2.0), "chimney": (6.0, 3.0), "windy": (6.0, 3.0),
    "sunset": (8.0, 5.0), "inversion": (8.0, 5.0), "report": (8.0, 5.0),
}
CLIP_S = 4.0
CLIP_FPS = 15.0
COLUMNS = 5


def render(scene: Path, output: Path, frames: int, start: float, size: str,
           fps: float = CLIP_FPS) -> None:
    command = [sys.executable, "-m", "pywgsmoke", "render", "--scene", str(scene), "--frames",
               str(frames), "--fps", str(fps), "--start", str(start), "--size", size,
               "--output", str(output), "--quiet"]
    print(" ".join(command[1:]), flush=True)
    subprocess.run(command, check=True)


def grid(stills: list[tuple[str, Path]], output: Path) -> None:
    """The stills in COLUMNS columns, each captioned with its example's name."""
    from PIL import Image, ImageDraw

    images = [(name, Image.open(path).convert("RGB")) for name, path in stills]
    w, h = images[0][1].size
    rows = -(-len(images) // COLUMNS)
    sheet = Image.new("RGB", (COLUMNS * w, rows * h), (16, 16, 16))
    draw = ImageDraw.Draw(sheet)
    for i, (name, image) in enumerate(images):
        x, y = (i % COLUMNS) * w, (i // COLUMNS) * h
        sheet.paste(image, (x, y))
        draw.rectangle((x, y, x + 8 * len(name) + 10, y + 16), fill=(0, 0, 0))
        draw.text((x + 5, y + 3), name, fill=(255, 255, 255))
    sheet.save(output)
    print(f"wrote {output} ({sheet.size[0]}x{sheet.size[1]})")


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help=f"examples (default: {', '.join(MOMENTS)})")
    parser.add_argument("--size", default="480x270", help="WIDTHxHEIGHT of each (480x270)")
    parser.add_argument("--no-clips", action="store_true", help="the stills only")
    args = parser.parse_args(argv)
    names = args.names or list(MOMENTS)
    unknown = [n for n in names if n not in MOMENTS or not (EXAMPLES / f"{n}.toml").is_file()]
    if unknown:
        print(f"unknown example(s): {', '.join(unknown)}", file=sys.stderr)
        return 2
    gallery = ROOT / "docs" / "gallery"
    gallery.mkdir(parents=True, exist_ok=True)
    for name in names:
        still, start = MOMENTS[name]
        render(EXAMPLES / f"{name}.toml", gallery / f"{name}.png", 1, still, args.size)
        if not args.no_clips:
            render(EXAMPLES / f"{name}.toml", gallery / f"{name}.mp4", int(CLIP_S * CLIP_FPS),
                   start, args.size)
    stills = [(name, gallery / f"{name}.png") for name in MOMENTS
              if (gallery / f"{name}.png").is_file()]
    grid(stills, ROOT / "docs" / "images" / "gallery.png")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
