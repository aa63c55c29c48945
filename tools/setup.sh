#!/usr/bin/env bash
# One-step set-up on a fresh machine: a WebGPU adapter (Mesa's lavapipe when there is no GPU
# driver), a virtual environment in .venv, and the package with its test and gui extras.
#   bash tools/setup.sh            # then: .venv/bin/pywgsmoke
# Environment: PYTHON (default python3), VENV (default .venv), EXTRAS (default test,gui).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
VENV=${VENV:-.venv}
EXTRAS=${EXTRAS:-test,gui}

have_vulkan_icd() {
  local f
  for f in /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json \
           /usr/local/share/vulkan/icd.d/*.json; do
    [ -e "$f" ] && return 0
  done
  return 1
}

if ! have_vulkan_icd && [ "$(uname -s)" = "Linux" ]; then
  echo "setup: no Vulkan driver found; installing Mesa's lavapipe (mesa-vulkan-drivers)" >&2
  if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
  elif command -v sudo >/dev/null && command -v apt-get >/dev/null; then
    sudo apt-get update -qq
    sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
  else
    echo "setup: install a Vulkan driver (Debian/Ubuntu: mesa-vulkan-drivers) and rerun" >&2
    exit 1
  fi
fi

if [ ! -x "$VENV/bin/python" ]; then
  "$PYTHON" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null 2>&1 || true
"$VENV/bin/python" -m pip install -q -e ".[$EXTRAS]"
echo "setup: done ($("$VENV/bin/python" -c 'import wgpu; print("wgpu", wgpu.__version__)'))" >&2
