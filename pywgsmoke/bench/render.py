"""Render benchmark: GPU ms per pass and the Python time to encode one frame.

A fixed plume of ``--particles`` particles (``ParticleSet.column``, the default emitter's
place, as wide and tall as the default scene's plume, older higher up) is drawn at ``--size``
with each slice count of ``--slices``, seen by the default camera in the default scene. GPU
times come from timestamp queries (``FrameTimer``; without the feature only the whole frame's
wall time). The encode time is the Python time from ``create_command_encoder`` to ``finish()``
of one frame, uniforms included, no GPU wait: what a 60 FPS frame budget has to spare for it.
The shadow map is drawn only when the scene changes; it is timed on every measured frame
anyway and reported apart.

``--seed-look`` times the report's renderer (``RenderParams.report_look()``); ``--set`` changes
fields (``--set shafts=off,light_blur=2``); ``--techniques`` times the default and then each
technique switched off on its own, with the GPU time it saves.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--particles", type=int, default=50_000, help="particles (default 50000)")
    parser.add_argument("--size", default="1280x720", help="WIDTHxHEIGHT pixels (default 1280x720)")
    parser.add_argument(
        "--slices", default="32,64", help="comma-separated slice counts (default 32,64)"
    )
    parser.add_argument(
        "--frames", type=int, default=5, help="timed frames per setting (default 5)"
    )
    parser.add_argument(
        "--public-api", action="store_true",
        help="record the slices with wgpu-py's public API only (no fastpass), for comparison",
    )
    parser.add_argument(
        "--eye-scale", type=float, default=None,
        help="eye buffer size as a fraction of the output (RenderParams.eye_scale)",
    )
    parser.add_argument("--seed-look", action="store_true",
                        help="time the report's renderer (RenderParams.report_look())")
    parser.add_argument("--set", default="", metavar="KEY=VALUE,...",
                        help="RenderParams fields to change, e.g. shafts=off,light_blur=2")
    parser.add_argument("--techniques", action="store_true",
                        help="time the default, then each technique off on its own")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead")


def default_args(quick: bool = False) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args([])
    if quick:
        args.particles, args.size, args.slices, args.frames = 5000, "320x180", "16", 2
    return args


def _parse(args) -> tuple[int, tuple[int, int], list[int], int]:
    from ..cli import parse_size

    width, height = parse_size(args.size)
    try:
        slices = [int(s) for s in str(args.slices).split(",") if s.strip()]
    except ValueError:
        raise ValueError(f"--slices={args.slices!r} must be integers separated by commas") from None
    if not slices:
        raise ValueError("--slices is empty")
    if args.particles < 0:
        raise ValueError(f"--particles={args.particles} must be >= 0")
    if args.frames < 1:
        raise ValueError(f"--frames={args.frames} must be >= 1")
    return args.particles, (width, height), slices, args.frames


#: What --techniques switches off, one at a time: RenderParams field -> its "off" value.
TECHNIQUES = {
    "smooth_falloff": False, "edge_detail": 0.0, "fine_edge": False, "sprite_growth": 0.0,
    "fade_in": 0.0,
    "top_fade": 0.0, "lone_fade": 0.0, "smoke_amount": False, "shutter": 0.0,
    "soft_particles": False,
    "unified_extinction": False, "per_pixel_light": False, "phase_g": 0.0,
    "scattering_octaves": 1, "self_shadow": 0.0, "sky_from_above": False, "powder": 0.0,
    "ambient_occlusion": False, "depth_upsample": False, "tone_contrast": 1.0,
    "shafts": "off", "tone_map": "aces", "scene_antialias": False, "fire_light": 0.0,
}


def parse_set(text: str) -> dict:
    """``key=value,...`` as RenderParams changes (numbers, true/false, or strings)."""
    import ast

    changes = {}
    for item in filter(None, (t.strip() for t in str(text).split(","))):
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set {item!r}: use KEY=VALUE")
        low = value.strip().lower()
        if low in ("true", "false"):
            changes[key.strip()] = low == "true"
            continue
        try:
            changes[key.strip()] = ast.literal_eval(value.strip())
        except (ValueError, SyntaxError):
            changes[key.strip()] = value.strip()
    return changes


def measure(device, particles: int, size, slices: int, frames: int,
            fast_encode: bool = True, eye_scale: float | None = None,
            params=None) -> dict:
    """One setting: {'gpu_ms': {pass: median ms}, 'gpu_total_ms', 'encode_ms', ...}.
    ``params``: the RenderParams (default: the defaults), ``slices`` and ``eye_scale``
    applied on top."""
    from .. import gpu
    from ..render import FrameTimer, ParticleSet, Renderer, RenderParams
    from ..render.camera import OrbitCamera
    from ..render.graph import OUTPUT_FORMAT

    params = (params or RenderParams()).replace(slices=slices)
    if eye_scale is not None:
        params = params.replace(eye_scale=eye_scale)
    renderer = Renderer(device, size, None, params, fast_encode=fast_encode)
    source = ParticleSet.column(device, particles, (0.0, 0.1, 0.0), 0.3, 2.4, lifetime=16.0,
                                capacity=max(particles, 1))
    camera = OrbitCamera()
    view = renderer.graph.output.view
    timer = FrameTimer(device)
    renderer.render(source, camera)  # warm-up: pipelines, bind groups
    per_pass: dict[str, list[float]] = {}
    encode_ms: list[float] = []
    for _ in range(frames):
        # Python cost of a frame, untimed by the GPU (no timestamp writes).
        t0 = time.perf_counter()
        encoder = device.create_command_encoder()
        renderer.encode(encoder, source, camera, view, OUTPUT_FORMAT)
        buffer = encoder.finish()
        encode_ms.append((time.perf_counter() - t0) * 1e3)
        device.queue.submit([buffer])
        gpu.sync(device)
        timer.begin()
        renderer.invalidate_shadow_map()  # timed too, reported apart: drawn once per scene
        renderer.render(source, camera, target=renderer.graph.output.texture, timer=timer)
        for name, ms in timer.read().items():
            per_pass.setdefault(name, []).append(ms)
    gpu_ms = {name: statistics.median(v) for name, v in per_pass.items()}
    shadow_ms = gpu_ms.pop("shadow_map", None)
    return {
        "particles": particles,
        "size": list(size),
        "slices": slices,
        "frames": frames,
        "timestamps": timer.gpu,
        "gpu_ms": gpu_ms,
        "gpu_total_ms": sum(gpu_ms.values()),
        "shadow_map_ms": shadow_ms,
        "encode_ms": statistics.median(encode_ms),
        "encode_ms_min": min(encode_ms),
        "fast_encode": renderer.slices.fast,
    }


def _base_params(args):
    from ..render import RenderParams

    base = RenderParams.report_look() if getattr(args, "report_look", False) else RenderParams()
    changes = parse_set(getattr(args, "set", ""))
    try:
        return base.replace(**changes)
    except TypeError as exc:
        raise ValueError(f"--set: {exc}") from None


def techniques(device, particles, size, slices, frames, fast, eye_scale, base) -> list[dict]:
    """Each technique of TECHNIQUES off on its own, measured between two measurements with
    everything on (the machine's speed drifts; the pair's mean is its reference): GPU total
    per frame, and what switching it off saves."""

    def total(params) -> dict:
        return measure(device, particles, size, slices, frames, fast, eye_scale, params)

    rows = []
    before = total(base)
    for name, off in TECHNIQUES.items():
        off_result = total(base.replace(**{name: off}))
        after = total(base)
        reference = 0.5 * (before["gpu_total_ms"] + after["gpu_total_ms"])
        rows.append({"setting": f"{name}={off}", "gpu_total_ms": off_result["gpu_total_ms"],
                     "reference_ms": reference,
                     "saved_ms": reference - off_result["gpu_total_ms"],
                     "encode_ms": off_result["encode_ms"], "gpu_ms": off_result["gpu_ms"]})
        before = after
    return rows


def main(args) -> int:
    from .. import gpu

    particles, size, slice_counts, frames = _parse(args)
    base = _base_params(args)
    device = gpu.get_device()
    adapter = gpu.describe_adapter(gpu.choose_adapter())
    fast = not getattr(args, "public_api", False)
    if getattr(args, "techniques", False):
        rows = techniques(device, particles, size, slice_counts[0], frames, fast,
                          args.eye_scale, base)
        if args.json:
            print(json.dumps({"adapter": adapter, "techniques": rows}, indent=2))
            return 0
        print(f"adapter: {adapter}")
        print(f"{particles} particles, {size[0]}x{size[1]}, {slice_counts[0]} slices, GPU ms "
              f"per frame (median of {frames}); each technique off on its own, between two "
              "runs with all on:")
        for row in rows:
            print(f"  {row['setting']:28s} {row['gpu_total_ms']:9.1f} (all on "
                  f"{row['reference_ms']:.1f}: {row['saved_ms']:+.1f} ms saved, "
                  f"{100.0 * row['saved_ms'] / row['reference_ms']:+.0f} %)")
        return 0
    results = [measure(device, particles, size, s, frames, fast, args.eye_scale, base)
               for s in slice_counts]
    if args.json:
        print(json.dumps({"adapter": adapter, "results": results}, indent=2))
        return 0
    print(f"adapter: {adapter}")
    for r in results:
        print(f"\n{r['particles']} particles, {r['size'][0]}x{r['size'][1]}, {r['slices']} slices "
              f"(median of {r['frames']} frames)")
        how = "fastpass" if r["fast_encode"] else "public API"
        print(f"  Python encode ({how}): {r['encode_ms']:.2f} ms (min {r['encode_ms_min']:.2f})")
        label = "GPU per pass" if r["timestamps"] else "wall clock (no timestamp-query)"
        print(f"  {label}:")
        for name, ms in sorted(r["gpu_ms"].items(), key=lambda kv: -kv[1]):
            print(f"    {name:18s} {ms:9.2f} ms")
        print(f"    {'total per frame':18s} {r['gpu_total_ms']:9.2f} ms")
        if r["shadow_map_ms"] is not None:
            ms = r["shadow_map_ms"]
            print(f"    {'shadow_map':18s} {ms:9.2f} ms (only when the scene changes)")
    return 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser)
    sys.exit(main(parser.parse_args()))
