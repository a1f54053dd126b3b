#!/usr/bin/env bash
# Installs every Debian 12 package rrr needs to build, test and run. Run as root; idempotent:
# packages already present are left as they are. Set RRR_SETUP_SKIP=1 to skip (e.g. in a
# container that was provisioned already).
set -euo pipefail

if [ "${RRR_SETUP_SKIP:-0}" = "1" ]; then
  echo "setup: skipped (RRR_SETUP_SKIP=1)"
  exit 0
fi

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git ccache
  # network and math
  libtorch-dev libeigen3-dev
  # headers of the Gloo library Debian's libtorch is built with (c10d data parallelism, train/)
  libgloo-dev
  # libtorch's matrix products run 20-35x slower on Debian's reference BLAS
  libopenblas0-pthread
  # images, video, configs, datasets, command line, tests, JSON, logging
  libopencv-dev libyaml-cpp-dev libhdf5-dev libcli11-dev libgtest-dev libgmock-dev
  nlohmann-json3-dev libspdlog-dev libbenchmark-dev
  # .npz archives (libzip's CMake package also wants its tools)
  libzip-dev zipcmp zipmerge ziptool
  # point-map metrics and the refinement cross-check
  libopen3d-dev libceres-dev
  # real video clips for the reconstruction tests
  opencv-doc
  # COLMAP itself reads and bundle-adjusts the COLMAP model rrr writes (tests/cli/export_cli_test.cpp)
  colmap
  # node runs the Khronos glTF validator on scene.glb (npm package, installed below)
  nodejs
  # rrr view: its HTTP server; headless Chromium loads the page in the tests
  libcpp-httplib-dev chromium
  # the fuzzing campaign (scripts/fuzz.sh): clang with libFuzzer and the sanitizers
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# From npm, pinned, into tools/npm/ (git-ignored): three.js, which `rrr view`'s page uses, and the
# Khronos glTF validator of the scene.glb tests. Without npm or a network it is a warning: the tests
# that need them say they are skipped, and `rrr view` says what is missing.
npm_packages=(three@0.187.0 gltf-validator@2.0.0-dev.3.10)
install_npm_packages() {
  local missing_npm=()
  for spec in "${npm_packages[@]}"; do
    local name="${spec%@*}" version="${spec##*@}"
    local manifest="$root/tools/npm/node_modules/$name/package.json"
    if ! { [ -f "$manifest" ] && grep -q "\"version\": \"$version\"" "$manifest"; }; then missing_npm+=("$spec"); fi
  done
  [ ${#missing_npm[@]} -eq 0 ] && return 0
  if ! command -v npm >/dev/null 2>&1; then
    if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends npm || true
    fi
  fi
  if ! command -v npm >/dev/null 2>&1; then
    echo "setup: warning: npm not found; not installed: ${missing_npm[*]}" >&2
    return 0
  fi
  echo "setup: installing ${missing_npm[*]} into tools/npm/"
  npm install --prefix "$root/tools/npm" --no-audit --no-fund --loglevel=error "${missing_npm[@]}" ||
    echo "setup: warning: npm could not install ${missing_npm[*]}" >&2
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  install_npm_packages
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "setup: missing packages: ${missing[*]}" >&2
  echo "setup: run this script as root (or install them with apt-get)" >&2
  exit 1
fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_npm_packages
echo "setup: done"
