"""Bitonic sort benchmark: GPU ms and pairs/s per size, against numpy's stable argsort.

``pywgsmoke bench sort [--n N ...] [--repeats R] [--json]``. GPU time is the sum of the sort's
timestamped passes when the adapter has ``timestamp-query``; otherwise the wall clock of
submit + wait (a tiny read_buffer), which includes the driver's overhead.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

DEFAULT_SIZES = (65536, 262144, 1048576)
QUICK_SIZES = (65536,)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--n", type=int, action="append", default=None, metavar="N",
        help=f"pairs to sort (repeatable; default {', '.join(map(str, DEFAULT_SIZES))})",
    )
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per size (median)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def default_args(quick: bool = True) -> argparse.Namespace:
    """Arguments for the ``pywgsmoke demo`` job (quick: one small size) or the full run."""
    sizes = QUICK_SIZES if quick else DEFAULT_SIZES
    return argparse.Namespace(n=list(sizes), repeats=3 if quick else 7, json=False)


def _time_gpu(device, n: int, repeats: int, seed: int) -> tuple[list[float], str, bool]:
    """Milliseconds per sort of n random pairs, the timing method, and whether it sorted."""
    from .. import gpu
    from ..gpu.sort import BitonicSorter

    keys = np.random.default_rng(seed).integers(0, 2**32, n, dtype=np.uint64).astype(np.uint32)
    values = np.arange(n, dtype=np.uint32)
    src_k, src_v = gpu.upload(device, keys), gpu.upload(device, values)
    kbuf, vbuf = gpu.storage_buffer(device, 4 * n), gpu.storage_buffer(device, 4 * n)
    sorter = BitonicSorter(device, n)
    timer = gpu.PassTimer(device)
    times = []
    for i in range(repeats + 1):  # the first run warms up (pipeline compilation on llvmpipe)
        encoder = device.create_command_encoder()
        encoder.copy_buffer_to_buffer(src_k, 0, kbuf, 0, 4 * n)
        encoder.copy_buffer_to_buffer(src_v, 0, vbuf, 0, 4 * n)
        # The unsorted copy is not what is measured: finish it first, so the wall-clock
        # fallback times the sort alone.
        device.queue.submit([encoder.finish()])
        gpu.sync(device)
        encoder = device.create_command_encoder()
        timer.begin()
        rec = gpu.PassRecorder(encoder, timer)
        sorter.encode(rec, kbuf, vbuf, n)
        rec.close()
        timer.resolve(encoder)
        device.queue.submit([encoder.finish()])
        ms = sum(timer.read().values())
        if i:
            times.append(ms)
    out = gpu.download(device, kbuf, np.uint32, n)
    ok = bool(np.array_equal(out, np.sort(keys)))
    return times, ("gpu timestamps" if timer.gpu else "wall clock"), ok


def _time_numpy(n: int, repeats: int, seed: int) -> list[float]:
    keys = np.random.default_rng(seed).integers(0, 2**32, n, dtype=np.uint64).astype(np.uint32)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        np.argsort(keys, kind="stable")
        times.append((time.perf_counter() - t0) * 1e3)
    return times


def run(device, sizes, repeats: int) -> list[dict]:
    """One result dict per size."""
    rows = []
    for n in sizes:
        gpu_ms, method, ok = _time_gpu(device, n, repeats, seed=n)
        np_ms = _time_numpy(n, repeats, seed=n)
        g, c = statistics.median(gpu_ms), statistics.median(np_ms)
        rows.append({
            "n": n, "gpu_ms": g, "pairs_per_s": n / (g * 1e-3), "numpy_ms": c,
            "ratio": c / g, "method": method, "sorted": ok, "repeats": repeats,
        })
    return rows


def main(args) -> int:
    from .. import gpu
    from ..gpu.sort import max_capacity

    sizes = list(args.n or DEFAULT_SIZES)
    device = gpu.get_device()
    limit = max_capacity(device)
    for n in sizes:
        if not 1 <= n <= limit:
            raise ValueError(f"--n {n} is outside 1 .. {limit} (this device's limit)")
    if args.repeats < 1:
        raise ValueError(f"--repeats {args.repeats} must be >= 1")
    info = gpu.device_adapter_info(device)
    adapter = f"{info.get('device', '?')} ({info.get('adapter_type', '?')}, " \
              f"{info.get('backend_type', '?')})"
    rows = run(device, sizes, args.repeats)
    if args.json:
        print(json.dumps({"adapter": adapter, "results": rows}, indent=2))
    else:
        print(f"adapter: {adapter}")
        print(f"bitonic sort of random u32 key/value pairs, median of {args.repeats} "
              f"({rows[0]['method']}); numpy: np.argsort(keys, kind='stable')")
        print(f"{'pairs':>9} {'gpu ms':>9} {'Mpairs/s':>9} {'numpy ms':>9} {'numpy/gpu':>9}")
        for r in rows:
            flag = "" if r["sorted"] else "  NOT SORTED"
            print(f"{r['n']:>9} {r['gpu_ms']:>9.2f} {r['pairs_per_s'] / 1e6:>9.1f} "
                  f"{r['numpy_ms']:>9.2f} {r['ratio']:>9.2f}{flag}")
    return 0 if all(r["sorted"] for r in rows) else 1
