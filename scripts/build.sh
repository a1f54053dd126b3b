#!/usr/bin/env bash
# Configures and builds rrr (Release) in ./build. Extra arguments are build targets
# (default: everything). RRR_BUILD_DIR, RRR_JOBS and CMAKE_ARGS override the defaults; for a
# PyTorch wheel's LibTorch on a GPU machine:
#   CMAKE_ARGS="-DCMAKE_PREFIX_PATH=$(python3 -c 'import torch;print(torch.utils.cmake_prefix_path)')" bash scripts/build.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RRR_BUILD_DIR:-$root/build}"
jobs="${RRR_JOBS:-$(nproc)}"
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  # shellcheck disable=SC2086
  cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
fi
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" --parallel "$jobs" "${targets[@]}"
