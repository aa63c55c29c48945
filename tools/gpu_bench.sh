#!/usr/bin/env bash
# The prepared benchmark for a machine with a real GPU, one run well inside 10 min: bench sim
# at 52k, 256k and 1M particles on the plain SPH path (the GPU's default), at 52k also on the
# lane path, with the bitonic grid and with the default scene's extensions; bench sort at 1M
# and 16M pairs; bench render at 52k 1920x1080; bench plume; `info`. Results go to $OUT
# (default ./gpu_bench_out) as JSON and text; copy the figures, with the card's name, into
# docs/benchmarks.md. The timeouts add up to 495 s, so a 10-minute call always returns what
# finished.
#   bash tools/gpu_bench.sh            # after bash tools/setup.sh
#   bash tools/device_kit.sh run       # on a borrowed machine without a package index
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-gpu_bench_out}
mkdir -p "$OUT"
PY=${PY:-.venv/bin/python}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
run() {  # name, timeout (s), command...
  local name=$1 limit=$2
  shift 2
  echo "== $name" >&2
  timeout "$limit" "$@" > "$OUT/$name.out" 2> "$OUT/$name.err"
  echo "   exit $? ($(wc -c < "$OUT/$name.out") bytes)" >&2
}
run info 30 "$PY" -m pywgsmoke info --memory 1000000
for n in 52000 256000; do
  run "sim_$n" 45 "$PY" -m pywgsmoke bench sim --particles "$n" --steps 30 --json
done
run sim_1000000 60 "$PY" -m pywgsmoke bench sim --particles 1000000 --steps 30 --json
# The same cube on the lane path (the CPU adapters' default): which path a GPU runs faster.
run sim_52000_lanes 40 "$PY" -m pywgsmoke bench sim --particles 52000 --steps 30 \
  --sph-path lanes --json
run sim_52000_bitonic 40 "$PY" -m pywgsmoke bench sim --particles 52000 --steps 30 \
  --grid-sort bitonic --json
run sim_52000_extensions 40 "$PY" -m pywgsmoke bench sim --particles 52000 --steps 30 \
  --extensions --json
run sort 60 "$PY" -m pywgsmoke bench sort --n 1048576 --n 16777216 --repeats 9 --json
run render 60 "$PY" -m pywgsmoke bench render --particles 52000 --size 1920x1080 \
  --slices 32,64 --frames 20 --json
run plume 35 "$PY" -m pywgsmoke bench plume --json
run frame 40 "$PY" -m pywgsmoke render --frames 1 --start 8 --size 1920x1080 \
  --output "$OUT/frame.png" --quiet
echo "results in $OUT" >&2
