#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET ...]: the fuzzing campaign. Builds the libFuzzer
# targets of tests/fuzz with clang, ASan and UBSan in build-fuzz/ (RRR_FUZZ_BUILD_DIR overrides),
# runs each for SECONDS_PER_TARGET (default 60) from a working copy of its seed corpus
# (tests/fuzz/corpus/<target>/ is read, never written), and prints per target the inputs run, the
# corpus grown and the findings (crash / leak / timeout / out-of-memory reproducers, kept in
# build-fuzz/findings/<target>/). Exits 1 when any target has a finding. Needs clang and
# libclang-rt-14-dev (scripts/setup.sh installs them).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RRR_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${1:-60}"
shift || true
all_targets=(safetensors npy ply colmap_text colmap_binary trajectory options run_outputs image dataset_json dataset_text backend_journal ppm_stream known_intrinsics)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all_targets[@]}")
if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz: clang++ not found (apt-get install clang libclang-rt-14-dev, or bash scripts/setup.sh)" >&2
  exit 2
fi
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DRRR_BUILD_FUZZERS=ON -DRRR_BUILD_TESTS=OFF >/dev/null
fi
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "${t}_fuzzer"); done
cmake --build "$build" --parallel "${RRR_JOBS:-$(nproc)}" "${build_targets[@]}" >/dev/null
total=0
failed=0
printf '%-14s %12s %10s %10s %9s\n' target inputs "corpus" "exec/s" findings
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  findings="$build/findings/$t"
  mkdir -p "$work" "$findings"
  # Reproducers of earlier campaigns go aside, so that the count below is this run's.
  if find "$findings" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'slow-unit-*' \) | grep -q .; then
    mkdir -p "$findings/earlier"
    find "$findings" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'slow-unit-*' \) -exec mv {} "$findings/earlier/" \;
  fi
  cp -n "$root/tests/fuzz/corpus/$t/"* "$work/" 2>/dev/null || true
  log="$build/findings/$t.log"
  # libFuzzer exits non-zero on a finding; the loop goes on to the next target.
  "$build/tests/fuzz/${t}_fuzzer" "$work" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2048 \
    -timeout=10 -artifact_prefix="$findings/" >"$log" 2>&1 || true
  inputs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  count=$(find "$findings" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'slow-unit-*' \) | wc -l)
  corpus=$(find "$work" -maxdepth 1 -type f | wc -l)
  printf '%-14s %12s %10s %10s %9s\n' "$t" "${inputs:-?}" "$corpus" "${speed:-?}" "$count"
  total=$((total + ${inputs:-0}))
  if [ "$count" -gt 0 ]; then failed=1; fi
done
echo "inputs in total: $total"
if [ "$failed" -ne 0 ]; then
  echo "fuzz: findings above; reproducers and logs in $build/findings/ (run a fuzzer with a reproducer file to replay it)" >&2
  exit 1
fi
