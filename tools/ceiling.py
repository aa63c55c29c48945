"""The adapter's own ceilings, and how close the SPH passes come to them.

Measures with GPU timestamps (wall clock where the adapter has none):
- FMA throughput: every invocation runs 8 independent vec4 fma chains (no memory traffic);
  one fma is 2 flops a lane.
- Copy bandwidth: a shader copying vec4s from one storage buffer to another (bytes read plus
  bytes written), and copy_buffer_to_buffer.
Then runs the `bench sim` scenario and counts what the density and force passes really
evaluate (numpy replays their searches): the density passes test every candidate of a group's
rows against the group's lanes (eight, two vec4, or four for a group of up to four; counted
whether a lane holds a particle or not, the useful share printed too), the force pass every
listed neighbour pair and integrates each particle, at FLOPS_DENSITY / FLOPS_FORCE flops a
pair and FLOPS_INTEGRATE a particle (counted from wgsl/sim/sph/lanes/density.wgsl,
lanes/force.wgsl and wgsl/sim/integrate.wgsl below).

    .venv/bin/python tools/ceiling.py [--particles 50000] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import numpy as np

# Flops per visited pair, counted from the inner loops of wgsl/sim/sph/lanes/density.wgsl and
# force.wgsl
# (add, mul, fma = 2, compare/select/max = 1, sqrt and division = 1 each):
#   density, per lane: d = pi - pj (3), r2 (5), h2 - r2 (1), max (1), cube (2), accumulate (1)
FLOPS_DENSITY = 13
#   force: d (3), dot (5), compare (2), sqrt (1), r > eps (1), d / r (3), h - r and max (2),
#   square (1), p_i + p_j (1), 2 rho_j (1), divide (1), scale and subtract the gradient (7),
#   v_j - v_i (3), lap: h - r, max, coef (3), divide by rho_j (1), scale and add (6)
FLOPS_FORCE = 41
# The force pass also integrates each particle (integrate.wgsl), per particle: lifetime (1),
# buoyancy and wind (8), acceleration with drag (12), velocity and position (12); the walls'
# compares and selects are left out.
FLOPS_INTEGRATE = 33

FMA_SHADER = """
@group(0) @binding(0) var<storage, read_write> out: array<vec4<f32>>;
override ITERATIONS: u32 = 512u;

@compute @workgroup_size(64)
fn fma_chains(@builtin(global_invocation_id) gid: vec3<u32>) {
    let seed = f32(gid.x) * 1e-7;
    var a0 = vec4<f32>(seed); var a1 = a0 + 0.1; var a2 = a0 + 0.2; var a3 = a0 + 0.3;
    var a4 = a0 + 0.4; var a5 = a0 + 0.5; var a6 = a0 + 0.6; var a7 = a0 + 0.7;
    let m = vec4<f32>(0.999999);
    let c = vec4<f32>(1e-6);
    for (var i = 0u; i < ITERATIONS; i++) {
        a0 = fma(a0, m, c); a1 = fma(a1, m, c); a2 = fma(a2, m, c); a3 = fma(a3, m, c);
        a4 = fma(a4, m, c); a5 = fma(a5, m, c); a6 = fma(a6, m, c); a7 = fma(a7, m, c);
    }
    out[gid.x] = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7;
}
"""

COPY_SHADER = """
@group(0) @binding(0) var<storage, read> src: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> dst: array<vec4<f32>>;

@compute @workgroup_size(64)
fn copy(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) n: vec3<u32>) {
    let i = gid.x + gid.y * n.x * 64u;
    if (i < arrayLength(&src)) {
        dst[i] = src[i];
    }
}
"""


# The test helpers (tests/groups.py, tests/references.py) are imported from tests/.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

def _time(device, record, repeats: int = 7) -> float:
    """Median GPU ms of the passes ``record(encoder, timer)`` records."""
    from pywgsmoke import gpu

    timer = gpu.PassTimer(device)
    times = []
    for _ in range(repeats + 1):
        timer.begin()
        enc = device.create_command_encoder()
        record(enc, timer)
        timer.resolve(enc)
        device.queue.submit([enc.finish()])
        times.append(sum(timer.read().values()))
    return statistics.median(times[1:])


def fma_gflops(device, invocations: int = 64 * 2048, iterations: int = 512) -> float:
    module = device.create_shader_module(code=FMA_SHADER)
    pipeline = device.create_compute_pipeline(layout="auto", compute={
        "module": module, "entry_point": "fma_chains", "constants": {"ITERATIONS": iterations}})
    from pywgsmoke import gpu

    out = gpu.storage_buffer(device, 16 * invocations)
    group = gpu.bind_group(device, pipeline, {0: out})

    def record(enc, timer):
        p = timer.compute_pass(enc, "fma")
        p.set_pipeline(pipeline)
        p.set_bind_group(0, group)
        p.dispatch_workgroups(invocations // 64)
        p.end()

    ms = _time(device, record)
    flops = invocations * iterations * 8 * 4 * 2
    return flops / (ms * 1e-3) / 1e9


def copy_gbps(device, mib: int) -> tuple[float, float]:
    """(shader copy, copy_buffer_to_buffer) in GB/s of bytes read + written."""
    from pywgsmoke import gpu
    from pywgsmoke.sim.kernels import dispatch_size

    size = mib * 2**20
    src = gpu.upload(device, np.ones(size // 4, np.float32))
    dst = gpu.storage_buffer(device, size)
    module = device.create_shader_module(code=COPY_SHADER)
    pipeline = device.create_compute_pipeline(layout="auto", compute={
        "module": module, "entry_point": "copy"})
    group = gpu.bind_group(device, pipeline, {0: src, 1: dst})
    groups = dispatch_size(size // 16)

    def shader(enc, timer):
        p = timer.compute_pass(enc, "copy")
        p.set_pipeline(pipeline)
        p.set_bind_group(0, group)
        p.dispatch_workgroups(*groups)
        p.end()

    ms_shader = _time(device, shader)
    # copy_buffer_to_buffer is not a pass: time it by wall clock around a sync.
    import time

    walls = []
    for _ in range(6):
        enc = device.create_command_encoder()
        enc.copy_buffer_to_buffer(src, 0, dst, 0, size)
        t0 = time.perf_counter()
        device.queue.submit([enc.finish()])
        gpu.sync(device)
        walls.append((time.perf_counter() - t0) * 1e3)
    ms_copy = statistics.median(walls[1:])
    return 2 * size / (ms_shader * 1e-3) / 1e9, 2 * size / (ms_copy * 1e-3) / 1e9


def _box_dims(params) -> np.ndarray:
    """Cells per axis of a grid over the whole box (the model's grid: the simulation fits
    its own to the particles, with the same cells where they are)."""
    span = np.asarray(params.domain_max) - np.asarray(params.domain_min)
    return np.maximum(1, np.ceil(span / params.cell_size - 1e-9)).astype(np.int64)


def _grid(pos: np.ndarray, params):
    """Cell coordinates, the sorted order (by cell, then index: the GPU orders each cell by
    slot, and the bench puts particle i in slot i) and the StartIndexList."""
    cs = params.cell_size
    lo = np.asarray(params.domain_min)
    dims = _box_dims(params)
    cells = np.clip(np.floor((pos - lo) / cs).astype(np.int64), 0, dims - 1)
    key = cells[:, 0] + dims[0] * (cells[:, 1] + dims[1] * cells[:, 2])
    order = np.lexsort((np.arange(len(pos)), key))
    starts = np.concatenate([[0], np.cumsum(np.bincount(key, minlength=int(np.prod(dims))))])
    return cells[order], key[order], pos[order], starts


def _row_ranges(lo3, hi3, cells, params, starts, dy, dz):
    """sim/sph/search.wgsl's row_range for boxes [lo3, hi3] in cells `cells`, row offset
    (dy, dz)."""
    h, cs = params.smoothing_radius, params.cell_size
    lo = np.asarray(params.domain_min)
    dims = _box_dims(params)
    y, z = cells[:, 1] + dy, cells[:, 2] + dz
    ok = (y >= 0) & (y < dims[1]) & (z >= 0) & (z < dims[2])
    ylo, zlo = lo[1] + y * cs, lo[2] + z * cs
    gy = np.maximum(np.maximum(ylo - hi3[:, 1], lo3[:, 1] - (ylo + cs)), 0)
    gz = np.maximum(np.maximum(zlo - hi3[:, 2], lo3[:, 2] - (zlo + cs)), 0)
    d2 = gy**2 + gz**2
    ok &= d2 < h * h
    w = np.sqrt(np.maximum(h * h - d2, 0))
    x0 = np.clip(np.floor((lo3[:, 0] - w - lo[0]) / cs), 0, dims[0] - 1).astype(np.int64)
    x1 = np.clip(np.floor((hi3[:, 0] + w - lo[0]) / cs), 0, dims[0] - 1).astype(np.int64)
    base = dims[0] * (np.clip(y, 0, dims[1] - 1) + dims[1] * np.clip(z, 0, dims[2] - 1))
    first, end = starts[base + x0], starts[base + x1 + 1]
    return np.where(ok, first, 0), np.where(ok, end, 0)


def density_lane_pairs(pos: np.ndarray, params) -> tuple[int, int]:
    """(lane-pairs the density passes evaluate, of which lanes holding a particle): every
    candidate of a group's rows against its lanes: 8 for a group of more than four and for a
    wide group, 4 for the others (the FOUR_LANES pipeline)."""
    from groups import group_ranges


    cells, key, spos, starts = _grid(pos, params)
    n = len(pos)
    range_lo, range_hi, wide = group_ranges(key, starts, int(_box_dims(params)[0]),
                                            params.wide_cell)
    firsts = np.flatnonzero((np.arange(n) - range_lo) % 8 == 0)
    size = np.minimum(range_hi[firsts] - firsts, 8)
    lanes = np.where((size > 4) | wide[firsts], 8, 4)
    lo3 = np.full((len(firsts), 3), np.inf)
    hi3 = np.full((len(firsts), 3), -np.inf)
    for k in range(8):
        p = spos[np.minimum(firsts + k, firsts + size - 1)]
        lo3, hi3 = np.minimum(lo3, p), np.maximum(hi3, p)
    reach = params.cells_per_h
    candidates = np.zeros(len(firsts), np.int64)
    for dz in range(-reach, reach + 1):
        for dy in range(-reach, reach + 1):
            first, end = _row_ranges(lo3, hi3, cells[firsts], params, starts, dy, dz)
            candidates += end - first
    return int((lanes * candidates).sum()), int((size * candidates).sum())


def neighbour_pairs(pos: np.ndarray, params) -> int:
    """Pairs (i, j), j != i, closer than h: what the force pass visits from the list."""
    cells, key, spos, starts = _grid(pos, params)
    h2 = params.smoothing_radius ** 2
    reach = params.cells_per_h
    total = 0
    for dz in range(-reach, reach + 1):
        for dy in range(-reach, reach + 1):
            first, end = _row_ranges(spos, spos, cells, params, starts, dy, dz)
            lengths = end - first
            i = np.repeat(np.arange(len(pos)), lengths)
            j = np.repeat(first - np.cumsum(lengths) + lengths, lengths) + np.arange(lengths.sum())
            d2 = ((spos[i] - spos[j]) ** 2).sum(axis=1)
            total += int(((d2 < h2) & (i != j)).sum())
    return total


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=50_000)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)

    from pywgsmoke import gpu
    from pywgsmoke.bench import sim as bench_sim

    device = gpu.get_device()
    gflops = fma_gflops(device)
    shader_bw, copy_bw = copy_gbps(device, 16)
    shader_bw_big, copy_bw_big = copy_gbps(device, 64)
    sim = bench_sim.run(args.particles, 10, 1e-4, device=device)
    params, pos, _ = bench_sim.scenario(args.particles)
    lane_pairs, useful = density_lane_pairs(pos.astype(np.float64), params)
    pairs = neighbour_pairs(pos.astype(np.float64), params)
    result = {
        "adapter": sim["adapter"],
        "fma_gflops": gflops,
        "copy_shader_gbps": shader_bw,
        "copy_buffer_gbps": copy_bw,
        "copy_shader_gbps_64mib": shader_bw_big,
        "copy_buffer_gbps_64mib": copy_bw_big,
        "particles": args.particles,
        "density_lane_pairs": lane_pairs,
        "density_useful_pairs": useful,
        "force_pairs": pairs,
    }
    # The passes themselves (bench_sim's stage times also hold the smaller passes around
    # them): the three density pipelines, and the force passes.
    n = args.particles
    passes = sim["passes"]
    for name, work, parts in (
            ("simulate_particle_density", lane_pairs * FLOPS_DENSITY,
             ("simulate_particle_density", "simulate_particle_density_four",
              "simulate_particle_density_wide")),
            ("simulate_particle", pairs * FLOPS_FORCE + n * FLOPS_INTEGRATE,
             ("simulate_particle", "simulate_particle_groups"))):
        ms = sum(passes.get(part, 0.0) for part in parts)
        if ms:
            achieved = work / (ms * 1e-3) / 1e9
            result[name] = {"ms": ms, "gflops": achieved, "fraction_of_fma": achieved / gflops}
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"adapter: {result['adapter']}")
    print(f"FMA throughput: {gflops:.1f} GFLOP/s")
    print(f"copy bandwidth, 16 MiB: shader {shader_bw:.1f} GB/s, copy_buffer_to_buffer "
          f"{copy_bw:.1f} GB/s; 64 MiB: {shader_bw_big:.1f} / {copy_bw_big:.1f} GB/s")
    print(f"{n} particles: density evaluates {lane_pairs / n:.1f} lane-pairs a particle "
          f"({useful / n:.1f} with a particle in the lane), force {pairs / n:.1f} pairs")
    for stage in ("simulate_particle_density", "simulate_particle"):
        if stage in result:
            r = result[stage]
            print(f"{stage}: {r['ms']:.2f} ms, {r['gflops']:.2f} GFLOP/s = "
                  f"{100 * r['fraction_of_fma']:.1f} % of FMA")
    return 0


if __name__ == "__main__":
    sys.exit(main())
