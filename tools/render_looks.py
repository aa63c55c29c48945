"""The side-by-side images of docs/rendering.md: each technique off (left) and on (right), and
the report's look against the default, on one state of the default scene.

    .venv/bin/python tools/render_looks.py [--start 8] [--size 960x540] [NAME ...]

The default scene is simulated to ``--start`` seconds once; every image then draws that same
state. Each comparison is ``docs/images/look_<name>.png``: two halves, off | on, either the
whole frame at half size or a crop of the full-size frame (for effects a few pixels wide).
Look at them before committing them.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "images"


@dataclasses.dataclass
class Look:
    name: str
    off: dict  # RenderParams changes that switch the technique off
    # A crop of the full-size frame: its centre (a world point, m) and its width (a fraction
    # of the frame's); None shows the whole frame at half size.
    crop: tuple[tuple[float, float, float], float] | None = None
    camera: dict = dataclasses.field(default_factory=dict)  # OrbitCamera changes
    on: dict = dataclasses.field(default_factory=dict)  # changes for the "on" side
    # Instead of the simulated state: a dense cloud lying on the floor around the lower
    # sphere (where the smoke meets surfaces at many places).
    floor_cloud: bool = False


#: The comparisons; "report" (the report's renderer and scene against the default) is apart.
PLUME = ((0.0, 1.2, 0.0), 0.4)
LOWER_SPHERE = ((0.12, 0.85, 0.0), 0.25)
UPPER_SPHERE_EDGE = ((-0.45, 1.6, 0.2), 0.125)
LOOKS = [
    Look("sprites", dict(smooth_falloff=False, noise_erosion=0.0, sprite_growth=0.0,
                         edge_detail=0.0), crop=PLUME),
    Look("detail", dict(edge_detail=0.0, noise_erosion=0.75), crop=PLUME),
    Look("form", dict(self_shadow=0.0, sky_from_above=False, powder=0.0, scattering_octaves=3,
                      scattering_weight=0.5, tone_contrast=1.0, exposure=1.0)),
    # The surfaces the smoke meets show through thinner smoke than the default's (both sides).
    Look("soft_particles", dict(soft_particles=False, sprite_alpha=0.15), floor_cloud=True,
         camera=dict(target=(0.1, 0.35, 0.0), distance=2.6, pitch=18.0),
         on=dict(sprite_alpha=0.15)),
    Look("per_pixel_light", dict(per_pixel_light=False), crop=PLUME),
    Look("phase", dict(phase_g=0.0, phase_back=0.0), crop=PLUME),
    Look("multiple_scattering", dict(scattering_octaves=1), crop=PLUME),
    Look("ambient_occlusion", dict(ambient_occlusion=False), crop=PLUME),
    Look("one_extinction", dict(unified_extinction=False)),
    Look("depth_upsample", dict(depth_upsample=False, sprite_alpha=0.15), crop=UPPER_SPHERE_EDGE,
         on=dict(sprite_alpha=0.15)),
    Look("tone_map", dict(tone_map="aces")),
    Look("shafts", dict(shafts="off")),
    Look("light_blur", dict(light_blur=0.0), on=dict(light_blur=2.0), crop=PLUME),
    Look("slices", dict(slices=32), crop=PLUME),
    Look("lone_fade", dict(lone_fade=0.0), crop=((0.0, 1.9, 0.0), 0.25)),
    # The default shutter (1/60 s) stretches this slow smoke by a few mm: shown at 1/8 s.
    Look("motion", dict(shutter=0.0), crop=PLUME, on=dict(shutter=0.125)),
]


def _crop(img: np.ndarray, crop, size, camera) -> np.ndarray:
    """The crop of a full-size frame around a world point, scaled up (nearest) to about half
    the frame."""
    from pywgsmoke.render.frame import world_to_pixel

    (centre, w) = crop
    width, height = size
    cx, cy, _ = world_to_pixel(camera, size, centre)
    cw = int(w * width)
    ch = int(cw * height / width)
    x0 = int(min(max(cx - cw / 2, 0), width - cw))
    y0 = int(min(max(cy - ch / 2, 0), height - ch))
    part = img[y0:y0 + ch, x0:x0 + cw, :3]
    factor = max(1, (width // 2) // cw)
    return np.repeat(np.repeat(part, factor, 0), factor, 1)


def _half(img: np.ndarray) -> np.ndarray:
    """The frame at half size (2 x 2 means, in linear light)."""
    lin = (img[..., :3].astype(np.float64) / 255.0) ** 2.2
    h, w = lin.shape[0] // 2 * 2, lin.shape[1] // 2 * 2
    lin = lin[:h, :w].reshape(h // 2, 2, w // 2, 2, 3).mean(axis=(1, 3))
    return np.round(255.0 * lin ** (1 / 2.2)).astype(np.uint8)


def main(argv: list[str]) -> int:
    if not os.environ.get("XDG_RUNTIME_DIR"):
        path = tempfile.mkdtemp(prefix="xdg-")
        os.chmod(path, 0o700)
        os.environ["XDG_RUNTIME_DIR"] = path
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="comparisons to make (default: all)")
    parser.add_argument("--start", type=float, default=8.0, help="simulated seconds (8)")
    parser.add_argument("--size", default="960x540", help="full frame WIDTHxHEIGHT")
    args = parser.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))
    known = [look.name for look in LOOKS] + ["report"]
    names = args.names or known
    unknown = [n for n in names if n not in known]
    if unknown:
        print(f"unknown: {unknown}; known: {known}", file=sys.stderr)
        return 2

    import imageio.v3 as iio

    from pywgsmoke import gpu, scenefile
    from pywgsmoke.render.params import RenderParams
    from pywgsmoke.render.renderer import Renderer
    from pywgsmoke.render.scene import Scene
    from pywgsmoke.sim import Simulation

    config = scenefile.default()
    device = gpu.get_device()
    sim = Simulation(config.sim, device=device)
    sim.advance(args.start)
    print(f"{sim.alive_count} particles at t = {sim.time:.2f} s "
          f"({gpu.describe_adapter(gpu.choose_adapter())})")

    from pywgsmoke.render.particles import ParticleSet

    (sx, sy, sz), sr = config.sim.spheres[0]
    floor_cloud = ParticleSet.cloud(device, 3000, (sx, 0.15, sz), max(0.45, sy + sr), seed=5,
                                    lifetime=config.sim.lifetime,
                                    smoothing_radius=sim.params.smoothing_radius,
                                    world=sim.world)

    def frame(params, scene=None, camera=None, source=None):
        renderer = Renderer(device, size, scene or config.scene, params)
        return renderer.render(source or sim, camera or config.camera)

    OUT.mkdir(parents=True, exist_ok=True)
    for look in LOOKS:
        if look.name not in names:
            continue
        camera = dataclasses.replace(config.camera, **look.camera)
        source = floor_cloud if look.floor_cloud else None
        on = frame(config.render.replace(**look.on), camera=camera, source=source)
        off = frame(config.render.replace(**look.off), camera=camera, source=source)
        if look.crop:
            halves = [_crop(img, look.crop, size, camera) for img in (off, on)]
        else:
            halves = [_half(img) for img in (off, on)]
        path = OUT / f"look_{look.name}.png"
        iio.imwrite(path, np.concatenate(halves, axis=1))
        print(f"wrote {path}")
    if "report" in names:
        # The report's renderer and scene (its sun, walls, tiled floor) on today's simulation.
        report = frame(RenderParams.report_look(), Scene.report())
        default = frame(config.render)
        path = OUT / "look_report.png"
        iio.imwrite(path, np.concatenate([_half(report), _half(default)], axis=1))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
