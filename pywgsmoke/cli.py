"""The command line: ``pywgsmoke info | bench ... | demo``.

Errors a user can cause (bad arguments, no adapter) print one line on stderr and exit 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import tempfile

#: bench subcommand -> module with add_arguments(parser) and main(args) -> int
BENCHES = {
    "sort": "pywgsmoke.bench_sort",
    "sim": "pywgsmoke.bench_sim",
    "render": "pywgsmoke.bench_render",
}


class UserError(Exception):
    """A problem the user can fix; printed as one line, exit code 2."""


def _quiet_environment() -> None:
    # Mesa prints an error line per adapter query without XDG_RUNTIME_DIR.
    if not os.environ.get("XDG_RUNTIME_DIR"):
        path = os.path.join(tempfile.gettempdir(), f"pywgsmoke-xdg-{os.getuid()}")
        os.makedirs(path, mode=0o700, exist_ok=True)
        os.environ["XDG_RUNTIME_DIR"] = path


def cmd_info(args) -> int:
    from . import gpu

    adapters = gpu.enumerate_adapters()
    if not adapters:
        raise gpu.NoAdapterError(gpu.NO_ADAPTER_HINT)
    chosen = gpu.choose_adapter(args.adapter)
    print("adapters:")
    for adapter in adapters:
        mark = "*" if adapter is chosen or adapter.info == chosen.info else " "
        print(f" {mark} {gpu.describe_adapter(adapter)}  [{adapter.info.get('description', '')}]")
    print(f"chosen: {gpu.describe_adapter(chosen)}")
    print(f"backend: {chosen.info.get('backend_type')}")
    print("limits used (adapter / requested):")
    device = gpu.create_device(chosen)
    for key in gpu.WEBGPU_DEFAULT_LIMITS:
        have = chosen.limits.get(key)
        got = device.limits.get(key)
        print(f"  {key}: {have} / {got}")
    print("features used:")
    for feature in gpu.OPTIONAL_FEATURES:
        state = "yes" if feature in device.features else "no (wall-clock timing instead)"
        print(f"  {feature}: {state}")
    if getattr(args, "memory", None):
        from . import memory

        memory.print_report(args.memory, device)
    return 0


def cmd_bench(args) -> int:
    module = importlib.import_module(BENCHES[args.bench])
    return module.main(args)


def cmd_demo(args) -> int:
    """The built-in default job until the renderer lands: info, then a short sort benchmark."""
    rc = cmd_info(argparse.Namespace(adapter=args.adapter, memory=None))
    if rc:
        return rc
    module = importlib.import_module(BENCHES["sort"])
    print()
    return module.main(module.default_args(quick=True))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pywgsmoke",
        description="Real-time SPH smoke on the GPU with volumetric shadows (wgpu + WGSL).",
    )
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

    bench = sub.add_parser("bench", help="benchmarks (not tests): sort, sim, render")
    bench_sub = bench.add_subparsers(dest="bench", required=True)
    for name, module_name in BENCHES.items():
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError:
            continue
        p = bench_sub.add_parser(name, help=(module.__doc__ or "").strip().splitlines()[0])
        module.add_arguments(p)
        p.set_defaults(func=cmd_bench)

    demo = sub.add_parser("demo", help="the default job: adapter info and a quick sort benchmark")
    demo.set_defaults(func=cmd_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    _quiet_environment()
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        args = parser.parse_args(["demo"] if argv is None else [*argv, "demo"])
    from .gpu import ADAPTER_ENV, NoAdapterError, ShaderError

    if args.adapter:
        os.environ[ADAPTER_ENV] = args.adapter

    try:
        return int(args.func(args) or 0)
    except (UserError, ValueError, NoAdapterError) as exc:
        print(f"pywgsmoke: error: {exc}", file=sys.stderr)
        return 2
    except ShaderError as exc:
        print(f"pywgsmoke: shader error: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("pywgsmoke: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
