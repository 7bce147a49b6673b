#!/usr/bin/env bash
# Runs sppnet's benchmarks on a machine that has a GPU driver but no package registry (and maybe no Vulkan loader).
#
#   scripts/device-bench.sh --build      # here: build the lean, portable binary into build-portable/
#   scripts/device-bench.sh [ARGS…]      # there: find a loader and the driver's ICD, list devices, then run
#                                        #   `sppnet-bench ARGS…`, or by default the whole set below
#
# The default set, each as one JSON document in RESULTS (default $OUT where that is set, else
# build-portable/results): bench gemm at the demo's and the paper's widths, bench train at the demo's size
# (grid 16, width 1/16, batch 50) and the paper's (width 1, batch 300), bench infer; the PyTorch peer on the GPU
# where the machine's python3 holds a CUDA PyTorch (SPPNET_PEER_PYTHON, --peer-device cuda), else on the CPU.
#
# The binary (apps/sppnet-bench) links only the runtime and net: Vulkan is opened at run time, libstdc++ is static,
# and libgomp travels in build-portable/lib. A loader can travel as Debian's libvulkan1 .deb in .gl/ (it is
# unpacked into a temporary folder, never into /).
set -euo pipefail
cd "$(dirname "$0")/.."
out=build-portable

if [ "${1:-}" = "--build" ]; then
  cmake -S . -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSPPNET_NATIVE=OFF >/dev/null
  cmake --build "$out" -j2 --target sppnet-bench
  mkdir -p "$out/lib"
  cp -L "$(g++ -print-file-name=libgomp.so.1)" "$out/lib/"
  echo "built $out/apps/sppnet-bench (carry $out to the device machine)"
  exit 0
fi

bin="$out/apps/sppnet-bench"
[ -x "$bin" ] || { echo "error: $bin missing: run scripts/device-bench.sh --build first" >&2; exit 2; }
export LD_LIBRARY_PATH="$PWD/$out/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"

# A Vulkan loader: the system's, else one unpacked from a carried .deb.
# (grep reads to the end: with pipefail, `grep -q` quitting early would fail ldconfig's write and the test.)
if ! ldconfig -p 2>/dev/null | grep 'libvulkan.so.1 ' >/dev/null; then
  deb=$(ls .gl/libvulkan1_*.deb 2>/dev/null | head -n 1 || true)
  [ -n "$deb" ] || { echo "error: no Vulkan loader here and no .gl/libvulkan1_*.deb to unpack" >&2; exit 2; }
  tmp=$(mktemp -d)
  dpkg -x "$deb" "$tmp"
  export SPPNET_VULKAN_LOADER=$(find "$tmp" -name 'libvulkan.so.1*' -type f | head -n 1)
  echo "loader: $SPPNET_VULKAN_LOADER (from $deb)"
fi

# The driver's ICD manifest, where the loader would not look by itself.
if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ]; then
  for icd in /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json /usr/share/vulkan/icd.d/nvidia_icd.json \
             /etc/vulkan/icd.d/nvidia_icd.json; do
    if [ -f "$icd" ]; then export VK_DRIVER_FILES=$icd; echo "ICD: $icd"; break; fi
  done
fi

lscpu 2>/dev/null | grep -E 'Model name|^CPU\(s\)' || true
command -v nvidia-smi >/dev/null && nvidia-smi -L || true
"$bin" devices
if [ $# -gt 0 ]; then exec "$bin" "$@"; fi

results=${RESULTS:-${OUT:-$out/results}}
mkdir -p "$results"
peer=(--peer-device cpu)
if python3 -c 'import torch, sys; sys.exit(0 if torch.cuda.is_available() else 1)' 2>/dev/null; then
  export SPPNET_PEER_PYTHON=${SPPNET_PEER_PYTHON:-$(command -v python3)}
  peer=(--peer-device cuda)
fi
run() {  # NAME ARGS…: one benchmark's JSON into RESULTS/NAME.json, its notes on stderr
  local name=$1; shift
  echo "== $name: sppnet-bench $*" >&2
  "$bin" "$@" --json > "$results/$name.json" || echo "error: $name failed (status $?)" >&2
}
run gemm_demo bench gemm --width 0.0625 --batch 50 --reps 5
run gemm_paper bench gemm --width 1 --batch 300 --reps 3
run train_demo bench train --grid 16 --width 0.0625 --batch 50 --steps 20 "${peer[@]}"
run train_paper bench train --grid 16 --width 1 --batch 300 --steps 5 "${peer[@]}"
run infer_paper bench infer --grid 16 --width 1 --steps 20 "${peer[@]}"
ls -l "$results" >&2
