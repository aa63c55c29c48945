#!/usr/bin/env bash
# tools/gpu_bench.sh on a borrowed GPU machine that cannot reach a package index (Python 3.12
# with numpy, imageio and pillow, no wgpu, maybe no Vulkan loader). Two halves:
#
#   bash tools/device_kit.sh fetch    # here, with network: wheels into .whl/, the Vulkan
#                                     # loader's .deb into .gl/ (both git-ignored, ~17 MB)
#   bash tools/device_kit.sh run      # there, from the repository root, with .whl and .gl
#                                     # carried: installs them, checks the adapter is a real
#                                     # GPU, then runs tools/gpu_bench.sh into $OUT
#
# `run` refuses to benchmark a CPU adapter (llvmpipe) or a missing one: a GPU figure taken on
# the wrong adapter is worse than none. Its steps print what they found, so one call shows
# where a set-up went wrong.
set -uo pipefail
cd "$(dirname "$0")/.."

# The newest releases, as CI resolves them (pyproject.toml takes wgpu 0.32 and newer); the
# device image has numpy, imageio and pillow already.
WHEELS=(wgpu==0.33.0 cffi==2.1.1 pycparser==3.12 rendercanvas==3.1.2 pyglm==2.8.3)
PY_VERSION=${PY_VERSION:-3.12}
# `run`: the interpreter there; DEVICE_KIT_ALLOW_CPU=1 lets a dry run of the kit go on with a
# CPU adapter (only to try the kit on a machine without a GPU; the figures mean nothing).
PYTHON=${PYTHON:-python3}

ignore() {  # path: keep it out of git without touching .gitignore
  mkdir -p .git/info
  grep -qxF "/$1/" .git/info/exclude 2>/dev/null || echo "/$1/" >> .git/info/exclude
}

fetch() {
  ignore .whl
  ignore .gl
  rm -rf .whl .gl
  python3 -m pip download -q --no-deps --only-binary=:all: --python-version "$PY_VERSION" \
    --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 \
    --platform manylinux2014_x86_64 -d .whl "${WHEELS[@]}" || exit 1
  mkdir -p .gl /tmp/amd64/partial
  local o=(-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64)
  apt-get "${o[@]}" update -qq >/dev/null || exit 1
  (cd .gl && apt-get "${o[@]}" download libvulkan1 2>/dev/null) || exit 1
  ls -l .whl .gl
  du -sh .whl .gl
  echo "device run: command 'bash tools/device_kit.sh run', carry [\".whl\", \".gl\"]," \
       "timeout_s 580" >&2
}

run() {
  : "${OUT:?run: OUT (the folder that comes back) is not set}"
  export PYTHONPATH=/tmp/site${PYTHONPATH:+:$PYTHONPATH} RENDERCANVAS_FORCE_OFFSCREEN=1
  local icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  if [ -z "${VK_DRIVER_FILES:-}" ] && [ -e "$icd" ]; then
    export VK_DRIVER_FILES=$icd
  fi
  local log="$OUT/device_setup.log"
  (
    echo "== $(date -u +%FT%TZ) $(uname -m) $("$PYTHON" --version 2>&1)" \
         "VK_DRIVER_FILES=${VK_DRIVER_FILES:-}"
    nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
    if ! ldconfig -p | grep -q 'libvulkan\.so\.1'; then
      echo "no Vulkan loader: unpacking .gl"
      for f in .gl/*.deb; do dpkg -x "$f" /; done
      ldconfig
    fi
    ldconfig -p | grep 'libvulkan\.so\.1' || { echo "still no libvulkan.so.1"; exit 1; }
    "$PYTHON" -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade \
      --target /tmp/site .whl/*.whl || exit 1
    "$PYTHON" -m pywgsmoke info || exit 1
  ) > "$log" 2>&1
  local status=$?
  cat "$log"
  [ $status -eq 0 ] || { echo "device_kit: set-up failed (see above)" >&2; exit 1; }
  local adapter
  adapter=$("$PYTHON" -c "from pywgsmoke import gpu; d = gpu.get_device(); \
print(gpu.device_adapter_info(d).get('device', ''))" 2>/dev/null)
  echo "adapter: ${adapter:-none}"
  [ "${DEVICE_KIT_ALLOW_CPU:-0}" = 1 ] && adapter="$adapter (DEVICE_KIT_ALLOW_CPU)"
  case "${adapter,,}" in
    *device_kit_allow_cpu*) ;;
    ""|*llvmpipe*|*lavapipe*|*swiftshader*)
      echo "device_kit: no GPU adapter (got '${adapter}'); not benchmarking" >&2
      exit 1 ;;
  esac
  # Only 8 files come back from the device: the runs' outputs travel as one archive, with
  # the frame and a summary (every run's stdout) beside it.
  local work=/tmp/gpu_bench_out
  rm -rf "$work"
  PY=$PYTHON OUT=$work bash tools/gpu_bench.sh
  tar -czf "$OUT/gpu_bench.tar.gz" -C "$work" .
  [ -e "$work/frame.png" ] && cp "$work/frame.png" "$OUT/"
  for f in "$work"/*.out; do echo "== $(basename "$f")"; cat "$f"; done > "$OUT/summary.txt"
  cat "$OUT/summary.txt"
}

case "${1:-}" in
  fetch) fetch ;;
  run) run ;;
  *) echo "usage: bash tools/device_kit.sh fetch|run (got '${1:-}')" >&2; exit 2 ;;
esac
