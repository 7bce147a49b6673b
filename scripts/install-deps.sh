#!/usr/bin/env bash
# Installs the Debian 12 packages sppnet builds, tests and runs with, skipping what is already there.
# Usage: scripts/install-deps.sh   (as root, or with sudo available)
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-tools vulkan-validationlayers glslang-tools spirv-tools
  libeigen3-dev libopencv-dev libembree-dev libtbb-dev
  libgtest-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libsqlite3-dev zlib1g-dev
  libopenmpi-dev openmpi-bin  # optional at build time: data-parallel training and sharded synthesis (mpirun)
  colmap  # the CliColmapRealData test builds a model with it
  python3-torch  # the PyTorch peer of bench train/infer, and the tests against scripts/torch_reference.py
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
