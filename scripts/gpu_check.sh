#!/usr/bin/env bash
# The GPU check: builds rrr's network modules against the LibTorch of this machine's PyTorch and
# runs, on the GPU, what a GPU user relies on. For a machine with an NVIDIA GPU, a CUDA PyTorch 2.x,
# CMake, Ninja and a C++17 compiler, and none of Debian's other packages.
#
#   bash scripts/gpu_check.sh                  # build, then run the three checks below on cuda
#   bash scripts/gpu_check.sh --deps DIR       # take the small libraries from the .deb files in DIR
#   bash scripts/gpu_check.sh --fetch-deps DIR # on a Debian 12 machine: download those .deb files
#   --out DIR      where the logs and JSON results go (default build-gpu/gpu_check)
#   --build DIR    the build folder (default build-gpu; reused by a second run)
#   --cpu          run everything on the CPU instead (a check of the script; small sizes)
# Environment: PYTHON (default python3) is the PyTorch to build against; RRR_TORCH_PREFIX replaces
# its CMake prefix (another LibTorch); RRR_GPU_CMAKE_ARGS adds configure arguments; RRR_JOBS.
#
# What it builds: RRR_MODULES=network (CMakeLists.txt) -- core, geometry, io without image codecs,
# model, the training core, tests/model, network_bench and network_train_check -- which needs LibTorch
# plus Eigen, yaml-cpp, nlohmann-json, CLI11 and GoogleTest, not OpenCV, HDF5, libzip, Ceres or
# Open3D (so no `rrr` program: that needs the whole tree). Those five come from the system when
# CMake finds them, else from --deps: Debian 12's packages libeigen3-dev libyaml-cpp-dev
# libyaml-cpp0.7 nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev (2 MB), unpacked into
# DIR/root, not installed.
#
# What it runs (each with a time limit; the whole check takes a few minutes on one H100):
#  1. parity: tests/model's network suites on the GPU (RRR_TEST_DEVICE=cuda): every parity fixture
#     in fp32 at the strict tolerance (TF32 off), the KV-cache streaming and attention-kernel
#     equalities (SDPA against the math path), and bf16 autocast at its stated tolerance
#     (max |d| <= 0.1 max |ref| per tensor, tests/model/parity_util.h);
#  2. speed: network_bench, r3_large at 504x378: the streaming step and the 16-frame causal clip,
#     latency, frames/s and the CUDA allocator's peak memory, in fp32 and in bf16;
#  3. training: network_train_check, two optimiser steps of the r3_tiny_a network on cuda:LOCAL_RANK
#     with a process group of one rank on NCCL (the back-end `distributed.backend: auto` picks),
#     bf16 autocast, AdamW; passes when the losses are finite and fall.
# Prints a summary and exits non-zero when any step fails. Expected output: docs/model.md, "GPU check".
set -uo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
deps=""
fetch_deps=""
build="$repo/build-gpu"
out=""
device=cuda
deb_packages=(libeigen3-dev libyaml-cpp-dev libyaml-cpp0.7 nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev)

say() { echo "gpu_check: $*"; }
die() {
  echo "gpu_check: $*" >&2
  exit 2
}
while [ $# -gt 0 ]; do
  case "$1" in
    --deps) deps="${2:?--deps needs a folder}"; shift ;;
    --fetch-deps) fetch_deps="${2:?--fetch-deps needs a folder}"; shift ;;
    --build) build="${2:?--build needs a folder}"; shift ;;
    --out) out="${2:?--out needs a folder}"; shift ;;
    --cpu) device=cpu ;;
    -h | --help)
      sed -n '2,34p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
  shift
done

# Folders given on the command line are relative to where the script was started.
abspath() { case "$1" in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac }
[ -n "$deps" ] && deps="$(abspath "$deps")"
[ -n "$out" ] && out="$(abspath "$out")"
build="$(abspath "$build")"

# ---- --fetch-deps: on a Debian 12 machine with apt ----
if [ -n "$fetch_deps" ]; then
  mkdir -p "$fetch_deps" && cd "$fetch_deps" || die "cannot make $fetch_deps"
  command -v apt-get >/dev/null || die "--fetch-deps needs apt-get (a Debian 12 machine)"
  apt-get download "${deb_packages[@]}" || die "apt-get download failed"
  say "downloaded ${#deb_packages[@]} packages to $fetch_deps; pass --deps $fetch_deps on the GPU machine"
  exit 0
fi

[ -n "$out" ] || out="$build/gpu_check"
mkdir -p "$out" || die "cannot make $out"
cd "$repo" || exit 2

# ---- the machine ----
python="${PYTHON:-python3}"
torch_info="$("$python" - <<'EOF' 2>&1
import torch
print(torch.__version__)
print(torch.utils.cmake_prefix_path)
print(int(torch.compiled_with_cxx11_abi()))
print(int(torch.cuda.is_available()))
print(torch.cuda.get_device_name(0) if torch.cuda.is_available() else "none")
print(torch.version.cuda or "none")
EOF
)" || die "no PyTorch: '$python -c \"import torch\"' failed: $torch_info"
mapfile -t info <<<"$torch_info"
torch_version="${info[0]}"
torch_prefix="${RRR_TORCH_PREFIX:-${info[1]}}"
say "PyTorch $torch_version (CUDA ${info[5]}), GPU: ${info[4]}, C++11 ABI: ${info[2]}"
[ "${info[2]}" = 1 ] || die "this PyTorch uses the pre-C++11 ABI; rrr links libraries built with the C++11 ABI (PyTorch wheels from 2.7 on use it)"
if [ "$device" = cuda ] && [ "${info[3]}" != 1 ]; then
  die "PyTorch sees no CUDA device (run with --cpu to check the script without one)"
fi
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | sed 's/^/gpu_check: nvidia-smi: /'

# ---- the small libraries: the system's, or the .deb files of --deps unpacked ----
prefix_path="$torch_prefix"
if [ -n "$deps" ]; then
  [ -d "$deps" ] || die "--deps $deps is not a folder"
  root="$deps/root"
  if [ ! -f "$root/.unpacked" ]; then
    rm -rf "$root" && mkdir -p "$root"
    found=0
    for deb in "$deps"/*.deb; do
      [ -e "$deb" ] || continue
      found=$((found + 1))
      if command -v dpkg-deb >/dev/null; then
        dpkg-deb -x "$deb" "$root" || die "cannot unpack $deb"
      else  # a .deb is an ar archive holding data.tar.*
        tmp="$(mktemp -d)"
        (cd "$tmp" && ar x "$deb" && tar -xf data.tar.* -C "$root") || die "cannot unpack $deb"
        rm -rf "$tmp"
      fi
    done
    [ "$found" -gt 0 ] || die "--deps $deps holds no .deb files (make them with --fetch-deps on a Debian 12 machine)"
    touch "$root/.unpacked"
    say "unpacked $found packages into $root"
  fi
  prefix_path="$prefix_path;$root/usr"
fi

# ---- build ----
jobs="${RRR_JOBS:-$(nproc)}"
say "configuring $build (RRR_MODULES=network)"
read -r -a extra_cmake_args <<<"${RRR_GPU_CMAKE_ARGS:-}"
if ! cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DRRR_MODULES=network \
  -DCMAKE_PREFIX_PATH="$prefix_path" "${extra_cmake_args[@]}" >"$out/configure.log" 2>&1; then
  tail -40 "$out/configure.log" >&2
  die "configure failed (log: $out/configure.log; missing libraries: pass --deps, see --help)"
fi
grep -E "^-- rrr: " "$out/configure.log" | sed 's/^-- /gpu_check: /'
targets=(test_model test_model_heads test_activation_checkpoint train_training_test network_bench network_train_check)
say "building ${targets[*]} ($jobs jobs)"
if ! cmake --build "$build" --parallel "$jobs" --target "${targets[@]}" >"$out/build.log" 2>&1; then
  grep -E "error|FAILED" "$out/build.log" | head -40 >&2
  die "build failed (log: $out/build.log)"
fi

# ---- the checks ----
declare -a results
status=0
run_step() {  # run_step NAME LIMIT_S COMMAND...
  local name="$1" limit="$2"
  shift 2
  say "== $name"
  local t0=$SECONDS
  timeout "$limit" "$@" >"$out/$name.log" 2>&1
  local rc=$?
  local took=$((SECONDS - t0))
  grep -E "^\[  (PASSED|FAILED) |tests? ran|network_train_check:|^step |streaming:|^clip|machine peak|peak GPU" \
    "$out/$name.log" | sed "s/^/gpu_check:   /" | head -40
  if [ $rc -eq 0 ]; then
    results+=("$name: passed (${took} s)")
  else
    results+=("$name: FAILED (exit $rc after ${took} s; log $out/$name.log)")
    status=1
  fi
}

if [ "$device" = cuda ]; then
  large=(--model-config configs/model/r3_large.yaml --height 378 --width 504 --stream-frames 8 --clip-frames 16)
else
  large=(--model-config configs/model/r3_small.yaml --height 112 --width 140 --stream-frames 3 --clip-frames 3)
fi
export RRR_TEST_DEVICE="$device"
run_step parity 300 "$build/tests/model/test_model" --gtest_filter='NetworkParity.*:Streaming.*:AttentionKernels.*'
run_step bench_fp32 240 "$build/bin/network_bench" "${large[@]}" --device "$device" --json "$out/bench_fp32.json"
run_step bench_bf16 240 "$build/bin/network_bench" "${large[@]}" --device "$device" --precision bf16 \
  --json "$out/bench_bf16.json"
MASTER_PORT="${MASTER_PORT:-29741}" run_step train 180 "$build/bin/network_train_check" --device "$device" \
  --backend auto --precision bf16 --case tests/data/parity/r3_tiny_a --json "$out/train.json"

say "summary (PyTorch $torch_version, device $device, results in $out):"
for r in "${results[@]}"; do say "  $r"; done
exit $status
