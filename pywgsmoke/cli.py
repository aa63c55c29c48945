"""The command line: ``pywgsmoke [run] | render | export | scene | info | bench ... | demo``.

Errors a user can cause print one line on stderr: a bad value or no usable adapter exits 2,
an output that could not be written (a full disk, say) 1, Ctrl-C 130 and SIGTERM 143. Any
other exception is a bug: its traceback is printed and the exit status is 1.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
import tempfile

from .app import BACKENDS, WINDOW_SIZE
from .errors import OutputError, ParameterError
from .export import FORMATS

#: bench subcommand -> module with add_arguments(parser) and main(args) -> int
BENCHES = {
    "sort": "pywgsmoke.bench.sort",
    "sim": "pywgsmoke.bench.sim",
    "render": "pywgsmoke.bench.render",
    "growth": "pywgsmoke.bench.growth",
    "plume": "pywgsmoke.bench.plume",
}


class UserError(ParameterError):
    """A problem the user can fix; printed as one line, exit code 2."""


#: Frame rates accepted by render and export, frames per simulated second.
FPS_RANGE = (0.1, 1000.0)
#: Most simulation steps one frame may take (1 / fps in steps of at most dt).
MAX_STEPS_PER_FRAME = 10_000


def plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def describe_files(paths) -> str:
    """One short phrase for the files written: the name, or the count and the first and last."""
    paths = [str(p) for p in paths]
    if not paths:
        return "nothing"
    if len(paths) == 1:
        return paths[0]
    return f"{len(paths)} files, {paths[0]} .. {paths[-1]}"


def frame_rate(option: str, fps: float, dt: float) -> float:
    """``fps`` within FPS_RANGE, and at most MAX_STEPS_PER_FRAME steps of ``dt`` a frame."""
    low, high = FPS_RANGE
    if not (math.isfinite(fps) and low <= fps <= high):
        raise UserError(f"{option}={fps}: allowed range {low}..{high} frames per simulated "
                        "second")
    steps = math.ceil(1.0 / (fps * dt) - 1e-9)
    if steps > MAX_STEPS_PER_FRAME:
        raise UserError(f"{option}={fps}: a frame would take {steps} steps of dt = {dt} s, at "
                        f"most {MAX_STEPS_PER_FRAME} allowed (raise --fps or the scene's dt)")
    return fps


def check_renderer_adapter(device) -> None:
    """UserError for an adapter the renderer cannot run on."""
    from .gpu import device_adapter_info

    info = device_adapter_info(device)
    if str(info.get("backend_type", "")).lower() == "opengl":
        name = info.get("device") or info.get("description") or "this adapter"
        raise UserError(
            f"the OpenGL adapter ({name}) cannot run the renderer (its shaders read depth "
            "textures, which wgpu's GLSL translation does not support); choose a Vulkan, "
            "Metal or DX12 adapter with --adapter")


def _quiet_environment() -> None:
    # Mesa prints an error line per adapter query without XDG_RUNTIME_DIR.
    if not os.environ.get("XDG_RUNTIME_DIR"):
        path = os.path.join(tempfile.gettempdir(), f"pywgsmoke-xdg-{os.getuid()}")
        os.makedirs(path, mode=0o700, exist_ok=True)
        os.environ["XDG_RUNTIME_DIR"] = path


def cmd_info(args) -> int:
    from . import gpu

    memory = getattr(args, "memory", None)
    if memory is not None:
        from .sim.params import SimParams
        from .spec import specs

        # As many as SimParams.max_particles allows.
        positive_int("--memory", memory, int(specs(SimParams)["max_particles"].high))
    adapters = gpu.enumerate_adapters()
    if not adapters:
        raise gpu.NoAdapterError(gpu.NO_ADAPTER_HINT)
    chosen = gpu.choose_adapter(args.adapter)
    device = gpu.create_device(chosen)
    if memory is not None:
        _check_memory_particles(memory, device)
    print("adapters:")
    for adapter in adapters:
        mark = "*" if adapter is chosen or adapter.info == chosen.info else " "
        print(f" {mark} {gpu.describe_adapter(adapter)}  [{adapter.info.get('description', '')}]")
    print(f"chosen: {gpu.describe_adapter(chosen)}")
    print(f"backend: {chosen.info.get('backend_type')}")
    print("limits used (adapter / requested):")
    for key in gpu.WEBGPU_DEFAULT_LIMITS:
        have = chosen.limits.get(key)
        got = device.limits.get(key)
        print(f"  {key}: {have} / {got}")
    print("features used:")
    for feature in gpu.OPTIONAL_FEATURES:
        state = "yes" if feature in device.features else "no (wall-clock timing instead)"
        print(f"  {feature}: {state}")
    if memory is not None:
        from .sim import memory as sim_memory

        sim_memory.print_report(memory, device)
    return 0


def _check_memory_particles(n: int, device) -> None:
    from .sim.layout import PARTICLE_DTYPE

    largest = min(device.limits["max-storage-buffer-binding-size"],
                  device.limits["max-buffer-size"])
    most = largest // PARTICLE_DTYPE.itemsize
    if n > most:
        raise UserError(f"--memory={n}: this adapter holds at most {most} particles "
                        f"({largest} bytes a buffer, {PARTICLE_DTYPE.itemsize} a particle)")


def cmd_bench(args) -> int:
    module = importlib.import_module(BENCHES[args.bench])
    try:
        return module.main(args)
    except ParameterError:
        raise
    except ValueError as exc:
        # The benches check their options with ValueErrors that start with the option's
        # name; any other ValueError is a bug and keeps its traceback.
        if str(exc).startswith("--"):
            raise UserError(str(exc)) from None
        raise


def positive_int(name: str, value: int, high: int) -> int:
    if not 1 <= value <= high:
        raise UserError(f"{name}={value}: allowed range 1..{high}")
    return value


def load_scene(args):
    """The scene of ``--scene`` (or the default), with ``--seed`` applied when given."""
    from . import scenefile

    config = scenefile.load(args.scene) if getattr(args, "scene", None) else scenefile.default()
    seed = getattr(args, "seed", None)
    if seed is not None:
        # The declaration of SimParams.seed checks it; the message names the option.
        try:
            config = scenefile.replace_sim(config, seed=seed)
        except ParameterError as exc:
            raise UserError(f"--seed={seed}: {exc.reason or exc}") from None
    return config


def cmd_scene(args) -> int:
    from . import scenefile

    if args.check:
        config = scenefile.load(args.check)
        sim = config.sim
        pool = plural(sim.max_particles, "particle")
        if sim.resolution not in (None, 1.0):  # a resolution of its own: the pool it gives
            pool = (f"{plural(sim.resolved(None).max_particles, 'particle')} at resolution "
                    f"{sim.resolution:g}")
        print(f"{args.check}: ok ({pool}, "
              f"{plural(len(config.sim.spheres), 'sphere')}, "
              f"{plural(config.render.slices, 'slice')})")
        return 0
    sys.stdout.write(scenefile.dump())
    return 0


def cmd_export(args) -> int:
    from .export import bytes_per_frame, export_frames, open_folder
    from .progress import Progress
    from .sim import Simulation
    from .stopping import StopRequests, exit_code

    frames = positive_int("--frames", args.frames, 1_000_000)
    config = load_scene(args)
    fps = frame_rate("--fps", args.fps, config.sim.dt)
    # From here a temporary folder exists: a signal must not end the process before it is
    # removed (or, with frames done, put in place).
    # The pool as its resolution sizes it, the larger of a CPU adapter's and a GPU's (the
    # device is not open yet).
    resolution = max(config.sim.resolution_for(kind) for kind in ("CPU", None))
    pool = math.ceil(config.sim.max_particles * resolution**3)
    with StopRequests() as stop:
        folder = open_folder(args.output, overwrite=args.overwrite,
                             need_bytes=bytes_per_frame(pool, args.format))
        try:
            sim = Simulation(config.sim)
            progress = Progress(frames, "export", enabled=not args.quiet)
            paths = export_frames(sim, frames, fps, folder, args.format, progress, stop=stop)
        except BaseException:
            folder.discard()
            raise
    what = f"{plural(len(paths), args.format + ' file')} to {args.output}"
    if stop.requested:
        print(f"pywgsmoke: interrupted after {plural(len(paths), 'frame')}; kept "
              f"{what if paths else 'nothing'}", file=sys.stderr)
        return exit_code(stop.signum)
    print(f"wrote {what} ({plural(sim.alive_count, 'particle')} at t = {sim.time:.3f} s)")
    return 0


MAX_SIZE = 8192


def parse_size(text: str, option: str = "--size", alternative: str = "") -> tuple[int, int]:
    """'WxH' -> (W, H), each 1..8192; errors name ``option`` and offer ``alternative`` (a
    value the option also takes) beside the form."""
    try:
        w, h = (int(v) for v in str(text).lower().split("x"))
    except ValueError:
        raise UserError(f"{option}={text}: expected WIDTHxHEIGHT, e.g. 640x360"
                        + (f", or {alternative}" if alternative else "")) from None
    if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
        raise UserError(f"{option}={text}: width and height must be 1..{MAX_SIZE}")
    return w, h


def cmd_render(args) -> int:
    """Offscreen frames of the scene into a PNG, a PNG pattern or a video."""
    from . import gpu
    from .progress import Progress
    from .stopping import StopRequests, exit_code
    from .video import FrameSink, check_output, frame_bytes

    frames = positive_int("--frames", args.frames, 1_000_000)
    width, height = parse_size(args.size)
    if not (math.isfinite(args.start) and 0 <= args.start <= 3600):
        raise UserError(f"--start={args.start}: allowed range 0..3600 s")
    kind = check_output(args.output, need_bytes=frame_bytes(width, height) * (2 if args.matte
                                                                           else 1))
    if kind == "mp4" and (width % 2 or height % 2):
        raise UserError(f"--size={args.size}: mp4 (H.264) needs an even width and height")
    config = load_scene(args)
    fps = frame_rate("--fps", args.fps, config.sim.dt)
    # Checks the output and the matte against it; no file is made before the first frame.
    sink = FrameSink(args.output, fps, matte=args.matte)

    from .render.renderer import Renderer
    from .sim import Simulation

    device = gpu.get_device()
    check_renderer_adapter(device)
    limit = device.limits["max-texture-dimension-2d"]
    if width > limit or height > limit:
        raise UserError(f"--size={args.size}: this adapter allows at most {limit} pixels a side")
    sim = Simulation(config.sim, device=device)
    renderer = Renderer(device, (width, height), config.scene, config.render)
    if args.start:
        sim.advance(args.start)
    progress = Progress(frames, "render", enabled=not args.quiet)
    with StopRequests() as stop:
        try:
            for frame in range(frames):
                if stop.requested:
                    break
                sim.advance(1.0 / fps)
                image = renderer.render(sim, config.camera)
                sink.add(image, renderer.matte() if args.matte else None)
                progress(frame + 1)
            # Still inside StopRequests: a second Ctrl-C cannot cut the file's finishing.
            written = sink.close(keep=True)
        except BaseException:
            sink.discard()
            raise
    if stop.requested:
        print(f"pywgsmoke: interrupted after {plural(sink.count, 'frame')}; kept "
              f"{describe_files(written)}", file=sys.stderr)
        return exit_code(stop.signum)
    print(f"wrote {describe_files(written)}: {plural(sink.count, 'frame')} {width}x{height}, "
          f"{plural(sim.alive_count, 'particle')} at t = {sim.time:.2f} s")
    return 0


def cmd_run(args) -> int:
    """The desktop window on the scene."""
    from .app import NoDisplayError, run

    size = parse_size(args.size)
    config = load_scene(args)
    try:
        return run(config, backend=args.backend, size=size, gui=False if args.no_gui else None)
    except NoDisplayError as exc:
        raise UserError(str(exc)) from None


def cmd_demo(args) -> int:
    """A check that the GPU path works, with no display: adapter info, a short sort
    benchmark."""
    rc = cmd_info(argparse.Namespace(adapter=args.adapter, memory=None))
    if rc:
        return rc
    module = importlib.import_module(BENCHES["sort"])
    print()
    return module.main(module.default_args(quick=True))


def version_text() -> str:
    """pywgsmoke's version, with wgpu's and Python's (what a bug report needs)."""
    import platform
    from importlib import metadata

    from . import __version__

    try:
        wgpu_version = metadata.version("wgpu")
    except metadata.PackageNotFoundError:
        wgpu_version = "not installed"
    return (f"pywgsmoke {__version__} (wgpu {wgpu_version}, Python "
            f"{platform.python_version()}, {platform.system() or 'unknown OS'})")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pywgsmoke",
        description="Real-time SPH smoke on the GPU with volumetric shadows (wgpu + WGSL). "
        "Without a command: run, the live window.",
    )
    parser.add_argument("--version", action="version", version=version_text())
    parser.add_argument(
        "--adapter", default=None, help="use the adapter whose name contains this text "
        "(also PYWGSMOKE_ADAPTER)"
    )
    sub = parser.add_subparsers(dest="command")

    info = sub.add_parser("info", help="list adapters, the chosen one, its limits and features")
    info.add_argument(
        "--memory", type=int, default=None, metavar="N",
        help="also print GPU memory needed for N particles",
    )
    info.set_defaults(func=cmd_info)

    bench = sub.add_parser("bench", help=f"benchmarks (not tests): {', '.join(BENCHES)}")
    bench_sub = bench.add_subparsers(dest="bench", required=True)
    for name, module_name in BENCHES.items():
        # The bench modules import nothing heavy at module level (wgpu is loaded when a bench
        # runs), so listing them costs no GPU set-up; a failing import is a bug and shows.
        module = importlib.import_module(module_name)
        p = bench_sub.add_parser(name, help=(module.__doc__ or "").strip().splitlines()[0])
        module.add_arguments(p)
        p.set_defaults(func=cmd_bench)

    export = sub.add_parser(
        "export", help="particle files per frame for ParaView, meshio or Blender",
        description="Simulate and write the living particles of every frame (every array: "
        "position, velocity, force, density, pressure, lifetime, temperature, smoke, age, "
        "material, slot) into a folder, one file a frame. "
        "The folder appears when the export is done; Ctrl-C keeps the frames done.")
    export.add_argument("--format", choices=FORMATS, default="vtp",
                        help="vtp: VTK XML PolyData with particles.pvd (ParaView; default); "
                        "vtu: VTK XML UnstructuredGrid with particles.pvd (meshio, ParaView); "
                        "ply: binary PLY (Blender, plyfile)")
    export.add_argument("--frames", type=int, required=True, metavar="N",
                        help="frames to write, 1..1000000")
    export.add_argument("--output", required=True, metavar="DIR",
                        help="folder for frame_00000.<format> ...: a new one (its parent must "
                        "exist), an empty one, or an earlier export's with --overwrite")
    export.add_argument("--overwrite", action="store_true",
                        help="replace an earlier export in --output (other files are never "
                        "touched: a folder holding any is refused)")
    export.add_argument("--fps", type=float, default=30.0,
                        help=f"frames per simulated second, {FPS_RANGE[0]:g}..{FPS_RANGE[1]:g} "
                        "(default 30)")
    export.add_argument("--scene", default=None, metavar="FILE", help="scene file (TOML)")
    export.add_argument("--seed", type=int, default=None,
                        help="emission seed (overrides the scene)")
    export.add_argument("--quiet", action="store_true", help="no progress on stderr")
    export.set_defaults(func=cmd_export)

    run = sub.add_parser("run", help="the desktop window, live (the default command)")
    run.add_argument("--scene", default=None, metavar="FILE", help="scene file (TOML)")
    run.add_argument("--seed", type=int, default=None, help="emission seed")
    run.add_argument("--backend", choices=BACKENDS, default="auto", metavar="NAME",
                     help="window toolkit: glfw (installed with pywgsmoke); qt (the first of "
                     "PySide6, PyQt6, PySide2, PyQt5 that is installed); or a binding by "
                     "name: pyside6, pyqt6, pyside2, pyqt5. Default auto: rendercanvas's "
                     "choice, glfw unless RENDERCANVAS_BACKEND names another")
    run.add_argument("--size", default=f"{WINDOW_SIZE[0]}x{WINDOW_SIZE[1]}", metavar="WxH",
                     help=f"window size, logical px (default {WINDOW_SIZE[0]}x{WINDOW_SIZE[1]})")
    run.add_argument("--no-gui", action="store_true",
                     help="no parameter panel even with imgui-bundle installed; the title bar "
                     "shows FPS, particles and GPU time")
    run.set_defaults(func=cmd_run)

    render = sub.add_parser(
        "render", help="render frames offscreen to PNG, PNG pattern, mp4 or gif")
    render.add_argument("--frames", type=int, default=120, metavar="N",
                        help="frames to render (default 120)")
    render.add_argument("--size", default="640x360", metavar="WxH",
                        help="image size in pixels (default 640x360)")
    render.add_argument("--output", default="smoke.mp4", metavar="PATH",
                        help="file.png (last frame), frames_%%04d.png (every frame), "
                        "file.mp4 or file.gif (default smoke.mp4)")
    render.add_argument("--scene", default=None, metavar="FILE", help="scene file (TOML)")
    render.add_argument("--seed", type=int, default=None,
                        help="emission seed (overrides the scene)")
    render.add_argument("--fps", type=float, default=30.0,
                        help=f"frames per simulated second, {FPS_RANGE[0]:g}..{FPS_RANGE[1]:g} "
                        "(default 30); also the video's frame rate")
    render.add_argument("--start", type=float, default=0.0, metavar="SECONDS",
                        help="simulated time before the first frame (default 0)")
    render.add_argument("--matte", action="store_true",
                        help="also write the smoke's coverage (as the composite draws it, at "
                        "the output size) beside each PNG frame as NAME_matte.png, 16-bit grey")
    render.add_argument("--quiet", action="store_true", help="no progress on stderr")
    render.set_defaults(func=cmd_render)

    scene = sub.add_parser("scene", help="print the default scene file, or check one")
    group = scene.add_mutually_exclusive_group()
    group.add_argument("--dump", action="store_true", help="print the default scene (default)")
    group.add_argument("--check", metavar="FILE", help="validate a scene file")
    scene.set_defaults(func=cmd_scene)

    demo = sub.add_parser("demo", help="check the GPU path without a display: adapter info "
                          "and a quick sort benchmark")
    demo.set_defaults(func=cmd_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    _quiet_environment()
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        args = parser.parse_args(["run"] if argv is None else [*argv, "run"])
    from .gpu import ADAPTER_ENV, NoAdapterError, ShaderError

    if args.adapter:
        os.environ[ADAPTER_ENV] = args.adapter

    try:
        rc = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe raises here, not at the interpreter's exit
        return rc
    except (ParameterError, NoAdapterError) as exc:
        print(f"pywgsmoke: error: {exc}", file=sys.stderr)
        return 2
    except OutputError as exc:
        print(f"pywgsmoke: error: {exc}", file=sys.stderr)
        return 1
    except ShaderError as exc:
        print(f"pywgsmoke: shader error: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("pywgsmoke: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`pywgsmoke info | head`): stop quietly, as `cat` does, and keep
        # the interpreter's final flush of stdout from raising again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
