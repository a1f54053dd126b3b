#!/usr/bin/env bash
# Builds everything and runs the whole GoogleTest suite through ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RRR_BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure --parallel "${RRR_TEST_JOBS:-$(nproc)}"
