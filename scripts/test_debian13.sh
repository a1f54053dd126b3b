#!/usr/bin/env bash
# Builds and tests rrr on LibTorch 2.x: Debian 13 ("trixie") in a debootstrap root, with Debian's
# own packages, no container runtime.
#
#   bash scripts/test_debian13.sh          # LibTorch 2.6 CPU: build everything, run the whole suite
#   bash scripts/test_debian13.sh --cuda   # LibTorch 2.6 CUDA 12.4 + NCCL: compile and link every
#                                          # program (a check of the CUDA build; nothing runs on a GPU)
#   --prepare-only                         # make the root and install its packages, build nothing
#
# Run as root (debootstrap and chroot need it). The root is made once and reused:
# RRR_DEBIAN13_ROOT (default /var/tmp/rrr-debian13) for the CPU variant, and the same path with
# "-cuda" appended for the CUDA one (the CUDA packages replace the CPU ones, so each variant has its
# own root). RRR_DEBIAN_MIRROR picks the mirror (default http://deb.debian.org/debian). A clean copy
# of the checkout (tracked and untracked-but-not-ignored files) is built inside the root in
# /rrr/src (only changed files replaced), with ccache in /var/cache/rrr-ccache, so a second run
# rebuilds only what changed.
# Exits with the status of the suite (CPU) or of the build (CUDA).
#
# The CUDA check: Debian's cuDNN package (nvidia-cudnn) downloads cuDNN from NVIDIA when it is
# configured, which these machines cannot do. The script makes that step a no-op and links with
# -Wl,--allow-shlib-undefined so that libtorch_cuda.so's missing libcudnn.so.9 does not stop the
# link; the programs it makes compile and link but cannot start. That is the point of the check:
# every translation unit compiles against the CUDA LibTorch with CUDA and NCCL compiled in.
set -euo pipefail

variant=cpu
prepare_only=0
for arg in "$@"; do
  case "$arg" in
    --cuda) variant=cuda ;;
    --prepare-only) prepare_only=1 ;;
    -h | --help)
      sed -n '2,23p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "test_debian13: unknown argument '$arg' (expected --cuda, --prepare-only or --help)" >&2
      exit 2
      ;;
  esac
done

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
base="${RRR_DEBIAN13_ROOT:-/var/tmp/rrr-debian13}"
root="$base"
[ "$variant" = cuda ] && root="$base-cuda"
mirror="${RRR_DEBIAN_MIRROR:-http://deb.debian.org/debian}"
jobs="${RRR_JOBS:-$(nproc)}"

say() { echo "test_debian13: $*"; }
if [ "$(id -u)" -ne 0 ]; then
  echo "test_debian13: run as root (debootstrap and chroot need it)" >&2
  exit 1
fi
if ! command -v debootstrap >/dev/null 2>&1; then
  say "installing debootstrap"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null
fi

# ---- the root file system (made once; an interrupted bootstrap is redone) ----
if [ ! -f "$root/.rrr-bootstrapped" ]; then
  say "making a Debian 13 root at $root (debootstrap --variant=minbase trixie)"
  rm -rf "$root"
  mkdir -p "$root"
  debootstrap --variant=minbase trixie "$root" "$mirror" >"$root.debootstrap.log" 2>&1 || {
    echo "test_debian13: debootstrap failed; see $root.debootstrap.log" >&2
    exit 1
  }
  touch "$root/.rrr-bootstrapped"
fi
# libtorch-cuda-dev is in contrib; the CUDA toolkit, NCCL and cuDNN it needs are in non-free.
components="main"
[ "$variant" = cuda ] && components="main contrib non-free"
echo "deb $mirror trixie $components" >"$root/etc/apt/sources.list"

mounts=()
cleanup() {
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[$i]}" 2>/dev/null || true; done
}
trap cleanup EXIT
for m in proc dev dev/pts; do
  if ! mountpoint -q "$root/$m"; then
    mkdir -p "$root/$m"
    mount --bind "/$m" "$root/$m"
    mounts+=("$root/$m")
  fi
done
cp -L /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
in_root() { chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin \
  LANG=C.UTF-8 OPENBLAS_CORETYPE="${OPENBLAS_CORETYPE:-}" DEBIAN_FRONTEND=noninteractive "$@"; }

# ---- packages: the same set as scripts/setup.sh, under Debian 13's names ----
packages=(build-essential cmake ninja-build pkg-config git ccache libeigen3-dev libopenblas0-pthread
  libopencv-dev libyaml-cpp-dev libhdf5-dev libcli11-dev libgtest-dev libgmock-dev nlohmann-json3-dev
  libspdlog-dev libbenchmark-dev libzip-dev zipcmp zipmerge ziptool libopen3d-dev libceres-dev opencv-doc
  libcpp-httplib-dev)
# Left out (their tests skip without them): colmap, nodejs and chromium (large; setup.sh has them).
if [ "$variant" = cuda ]; then
  packages+=(libtorch-cuda-dev nvidia-cuda-toolkit libnccl-dev libgloo-cuda-dev)
else
  packages+=(libtorch-dev libgloo-dev)
fi
stamp="$root/.rrr-packages-$(printf '%s\n' "${packages[@]}" | sha1sum | cut -c1-12)"
if [ ! -f "$stamp" ]; then
  say "installing ${#packages[@]} packages in the root ($variant variant)"
  in_root apt-get update -qq
  if [ "$variant" = cuda ]; then
    # nvidia-cudnn fetches cuDNN from NVIDIA in its postinst; let it fail, then replace that step
    # by a no-op so that dpkg can finish configuring everything else.
    in_root apt-get install -y -qq --no-install-recommends "${packages[@]}" >"$root.apt.log" 2>&1 || true
    if [ -f "$root/var/lib/dpkg/info/nvidia-cudnn.postinst" ]; then
      say "nvidia-cudnn: its download step is made a no-op (offline machine); cuDNN stays absent"
      printf '#!/bin/sh\nexit 0\n' >"$root/var/lib/dpkg/info/nvidia-cudnn.postinst"
    fi
    in_root dpkg --configure -a >>"$root.apt.log" 2>&1
    in_root apt-get install -y -qq --no-install-recommends "${packages[@]}" >>"$root.apt.log" 2>&1 || {
      echo "test_debian13: package installation failed; see $root.apt.log" >&2
      exit 1
    }
  else
    in_root apt-get install -y -qq --no-install-recommends "${packages[@]}" >"$root.apt.log" 2>&1 || {
      echo "test_debian13: package installation failed; see $root.apt.log" >&2
      exit 1
    }
  fi
  touch "$stamp"
fi
if [ "$prepare_only" = 1 ]; then
  say "root ready at $root ($variant variant); nothing built (--prepare-only)"
  exit 0
fi

# ---- a clean copy of the checkout ----
say "copying the checkout to $root/rrr/src"
# Files whose content changed are replaced (and so get a new time); unchanged ones keep theirs, so
# the build folder in the root rebuilds only what changed. Files gone from the checkout are removed.
staging="$root/rrr/src.new"
rm -rf "$staging"
mkdir -p "$staging" "$root/rrr/src"
(cd "$repo" && git ls-files -z --cached --others --exclude-standard |
  tar --null --ignore-failed-read -T - -cf - 2>/dev/null) | tar -xf - -C "$staging"
(cd "$staging" && find . -type f -print0) | while IFS= read -r -d '' f; do
  if ! cmp -s "$staging/$f" "$root/rrr/src/$f"; then
    mkdir -p "$(dirname "$root/rrr/src/$f")"
    cp "$staging/$f" "$root/rrr/src/$f"
  fi
done
(cd "$root/rrr/src" && find . -type f -print0) | while IFS= read -r -d '' f; do
  [ -e "$staging/$f" ] || rm -f "$root/rrr/src/$f"
done
rm -rf "$staging"

cmake_args=(-S /rrr/src -B /rrr/build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
if [ "$variant" = cuda ]; then
  undefined="-Wl,--allow-shlib-undefined"
  cmake_args+=(-DCMAKE_EXE_LINKER_FLAGS="$undefined" -DCMAKE_SHARED_LINKER_FLAGS="$undefined")
  say "CUDA check: linking with $undefined (libcudnn.so.9 is not installable offline); programs will not start"
fi
rm -f "$root/rrr/build/CMakeCache.txt"
in_root env CCACHE_DIR=/var/cache/rrr-ccache cmake "${cmake_args[@]}" >"$root/rrr/configure.log" 2>&1 || {
  cat "$root/rrr/configure.log" >&2
  exit 1
}
grep -E "^-- rrr: " "$root/rrr/configure.log" | sed 's/^-- /test_debian13: /'
say "building (logs: $root/rrr/build.log)"
if ! in_root env CCACHE_DIR=/var/cache/rrr-ccache cmake --build /rrr/build --parallel "$jobs" >"$root/rrr/build.log" 2>&1; then
  grep -E "error|FAILED" "$root/rrr/build.log" | head -40 >&2
  say "build FAILED"
  exit 1
fi
say "build passed (LibTorch $(grep -oE "LibTorch [0-9.]+" "$root/rrr/configure.log" | head -1 | cut -d" " -f2))"

if [ "$variant" = cuda ]; then
  say "CUDA variant: every translation unit compiled and every program linked; the suite runs in the CPU variant"
  exit 0
fi

say "running the suite"
set +e
in_root sh -c "cd /rrr/build && ctest --output-on-failure --parallel ${RRR_TEST_JOBS:-$(nproc)}" | tee "$root/rrr/test.log"
status=${PIPESTATUS[0]}
set -e
say "$(grep -E 'tests passed|tests failed' "$root/rrr/test.log" | tail -1)"
exit "$status"
