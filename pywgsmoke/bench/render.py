"""Render benchmark: GPU ms per pass and the Python time to encode one frame.

A fixed plume of ``--particles`` particles (``ParticleSet.column``, the emitter's shape) is drawn
at ``--size`` with each slice count of ``--slices``. GPU times come from timestamp queries
(``FrameTimer``; without the feature only the whole frame's wall time). The encode time is the
Python time from ``create_command_encoder`` to ``finish()`` of one frame, uniforms included,
no GPU wait: what a 60 FPS frame budget has to spare for it. The shadow map is drawn only when
the scene changes; it is timed on every measured frame anyway and reported apart.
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
    parser.add_argument("--json", action="store_true", help="print one JSON object instead")


def default_args(quick: bool = False) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args([])
    if quick:
        args.particles, args.size, args.slices, args.frames = 5000, "320x180", "16", 2
    return args


def _parse(args) -> tuple[int, tuple[int, int], list[int], int]:
    try:
        width, height = (int(v) for v in str(args.size).lower().split("x"))
    except ValueError:
        raise ValueError(f"--size={args.size!r} must be WIDTHxHEIGHT, e.g. 1280x720") from None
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


def measure(device, particles: int, size, slices: int, frames: int,
            fast_encode: bool = True, eye_scale: float | None = None) -> dict:
    """One setting: {'gpu_ms': {pass: median ms}, 'gpu_total_ms', 'encode_ms', ...}."""
    from .. import gpu
    from ..render import FrameTimer, ParticleSet, Renderer, RenderParams
    from ..render.camera import OrbitCamera
    from ..render.graph import OUTPUT_FORMAT

    params = RenderParams(slices=slices)
    if eye_scale is not None:
        params = params.with_(eye_scale=eye_scale)
    renderer = Renderer(device, size, None, params, fast_encode=fast_encode)
    source = ParticleSet.column(device, particles, (0.0, 0.1, 0.0), 0.12, 1.2,
                                capacity=max(particles, 1))
    camera = OrbitCamera()
    view = renderer.graph.output[1]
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
        renderer.render(source, camera, target=renderer.graph.output[0], timer=timer)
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


def main(args) -> int:
    from .. import gpu

    particles, size, slice_counts, frames = _parse(args)
    device = gpu.get_device()
    adapter = gpu.describe_adapter(gpu.choose_adapter())
    fast = not getattr(args, "public_api", False)
    results = [measure(device, particles, size, s, frames, fast, args.eye_scale)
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
