"""What a memory access costs inside a shader loop on this adapter (a benchmark, not a test).

On llvmpipe the price of a load or store decides how the SPH passes are written
(docs/benchmarks.md): every access whose address differs between the invocations of a SIMD
vector is a loop over the lanes with a bounds check per component. This measures, for one
dispatch of 256 x 64 invocations each doing 256 dependent loads:

- storage-buffer loads of u32, vec2, vec3 (16-byte stride) and vec4, and a vec4 of which only
  two components are used (does the compiler shrink the load?);
- storage and uniform-buffer loads whose address is the same for a whole workgroup against
  addresses that differ per invocation (is there a uniform fast path inside a loop?).

    .venv/bin/python tools/access_cost.py [--repeats 6] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics

import numpy as np
import wgpu

from pywgsmoke import gpu

INVOCATIONS = 256 * 64
LOADS = 256
WORDS = 4096  # elements in the table read (64 KiB of vec4: a uniform buffer's default limit)

WIDTH_SHADER = """
@group(0) @binding(0) var<storage, read> table: array<ELEMENT>;
@group(0) @binding(1) var<storage, read_write> out: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read> loads: array<u32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    var acc = vec4<u32>(0u);
    var k = gid.x * 7u;
    for (var j = 0u; j < loads[0]; j++) {
        let v = table[k & 4095u];
        acc += USE;
        // The next address depends on the value read, so the loads cannot be overlapped.
        k += 13u + (acc.x & 1u);
    }
    out[gid.x] = acc;
}
"""

WIDTHS = {
    "u32": ("u32", "vec4<u32>(v)"),
    "vec2<u32>": ("vec2<u32>", "vec4<u32>(v, v)"),
    "vec3<u32>": ("vec3<u32>", "vec4<u32>(v, 1u)"),
    "vec4<u32>": ("vec4<u32>", "v"),
    "vec4<u32>, two used": ("vec4<u32>", "vec4<u32>(v.xy, v.xy)"),
}

UNIFORMITY_SHADER = """
@group(0) @binding(0) var<SPACE> table: array<vec4<f32>, 4096>;
@group(0) @binding(1) var<storage, read_write> out: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> loads: array<u32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>,
        @builtin(workgroup_id) wid: vec3<u32>) {
    var acc = vec4<f32>(0.0);
    let start = START;
    for (var j = start; j < start + loads[0]; j++) {
        acc += table[j & 4095u];
    }
    out[gid.x] = acc;
}
"""

UNIFORMITY = {
    "storage, same address in a workgroup": ("storage, read", "wid.x * 16u"),
    "storage, address per invocation": ("storage, read", "gid.x * 16u"),
    "uniform, same address in a workgroup": ("uniform", "wid.x * 16u"),
    "uniform, address per invocation": ("uniform", "gid.x * 16u"),
}


def _pipeline(device, code, table, out, loads):
    module = device.create_shader_module(code=code)
    pipeline = device.create_compute_pipeline(
        layout="auto", compute={"module": module, "entry_point": "main"})
    group = device.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=[
        {"binding": 0, "resource": {"buffer": table}},
        {"binding": 1, "resource": {"buffer": out}},
        {"binding": 2, "resource": {"buffer": loads}},
    ])
    return pipeline, group


def measure(repeats: int = 6) -> dict:
    """Median ms of one dispatch for each variant, all variants alternated ``repeats`` times."""
    device = gpu.get_device()
    rng = np.random.default_rng(1)
    table = device.create_buffer_with_data(
        data=rng.integers(0, 100, WORDS * 4).astype(np.uint32),
        usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.UNIFORM)
    out = gpu.storage_buffer(device, INVOCATIONS * 16)
    loads = gpu.upload(device, np.array([LOADS], np.uint32))
    variants = {}
    for name, (element, use) in WIDTHS.items():
        code = WIDTH_SHADER.replace("ELEMENT", element).replace("USE", use)
        variants[f"load {name}"] = _pipeline(device, code, table, out, loads)
    for name, (space, start) in UNIFORMITY.items():
        code = UNIFORMITY_SHADER.replace("SPACE", space).replace("START", start)
        variants[f"load {name}"] = _pipeline(device, code, table, out, loads)
    timer = gpu.PassTimer(device, max_passes=4)
    times: dict[str, list[float]] = {name: [] for name in variants}
    for _ in range(repeats):
        for name, (pipeline, group) in variants.items():
            timer.begin()
            encoder = device.create_command_encoder()
            cpass = timer.compute_pass(encoder, name)
            cpass.set_pipeline(pipeline)
            cpass.set_bind_group(0, group)
            cpass.dispatch_workgroups(INVOCATIONS // 64)
            cpass.end()
            timer.resolve(encoder)
            device.queue.submit([encoder.finish()])
            times[name].append(timer.read()[name])
    info = gpu.device_adapter_info(device)
    return {
        "adapter": info.get("device") or info.get("description") or "unknown",
        "lane_loads": INVOCATIONS * LOADS,
        "ms": {name: statistics.median(v) for name, v in times.items()},
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=6)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats={args.repeats}: must be >= 1")
    result = measure(args.repeats)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"{result['adapter']}: {result['lane_loads']} loads a dispatch (median ms)")
    for name, ms in result["ms"].items():
        print(f"  {name:44s} {ms:8.3f} ms  {ms * 1e6 / result['lane_loads']:6.2f} ns a load")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
