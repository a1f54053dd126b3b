#!/usr/bin/env bash
# scripts/bench_official.sh: times the official Python R^3 code (github.com/KevinXu02/R3) on this
# CPU machine, as a speed baseline for rrr's tests/bench/network_bench.
#
#   bash scripts/bench_official.sh --r3-git DIR [--scratch DIR] [--config large|small]
#        [--height H --width W] [--frames N] [--warmup N] [--clip-frames N]
#        [--heap system|retain] [--kv-cache-mode all|dynamic] [--threads N] [--blas-threads N]
#
# What it does:
#  1. prepares SCRATCH (default /var/tmp/rrr-official):
#     - SCRATCH/R3: the official code, unpacked with `git archive HEAD` from a git directory given
#       by --r3-git DIR or the environment variable R3_GIT. Nothing of the official code is kept in
#       this repository: it is fetched at run time (`git clone --bare
#       https://github.com/KevinXu02/R3 DIR`);
#     - SCRATCH/root: Debian 12's python3-torch 1.13.1 and the Python packages it and the official
#       import chain need, `apt-get download`ed and `dpkg -x`ed (no pip, nothing installed);
#       torch's libraries link to the system's libtorch1.13, the one rrr links (scripts/setup.sh);
#     - SCRATCH/standins: small stand-ins, written by this script (our own code), for packages the
#       official import chain wants but Debian 12 lacks: einops (rearrange / repeat / reduce /
#       einsum), addict (Dict) and torchvision (transforms.Normalize / Compose);
#  2. runs scripts/bench_official.py (our driver) with /usr/bin/python3: the official model with
#     random weights, a warm-up stream, then a timed stream of per-frame online steps, optionally a
#     causal clip forward; --heap retain sets the glibc tunables that match what rrr does with
#     mallopt (freed memory stays in the process: mmap_max=0, trim_threshold 1 GiB);
#  3. prints one JSON line (the last line of stdout); the official code's own log goes to stderr.
#
# The numbers only count back to back with network_bench on the same machine, with the same
# environment (threads, OPENBLAS_NUM_THREADS, heap) for both; the weights are random, fp32.
#   network_bench: --model-config configs/model/r3_small.yaml (ours: --config small) or
#   configs/model/r3_large.yaml (--config large), same --height / --width; compare its
#   stream_step_median_s_frames_1_on with our median_s_frames_1_on.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
scratch=/var/tmp/rrr-official
config=small
height=""
width=""
frames=8
warmup=2
clip_frames=0
heap=system
kv_mode=all
threads=2
blas_threads=""
r3_git="${R3_GIT:-}"

usage() { sed -n '4,7p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

while [ $# -gt 0 ]; do
  case "$1" in
    --scratch) scratch="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --height) height="$2"; shift 2 ;;
    --width) width="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --clip-frames) clip_frames="$2"; shift 2 ;;
    --heap) heap="$2"; shift 2 ;;
    --kv-cache-mode) kv_mode="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --blas-threads) blas_threads="$2"; shift 2 ;;
    --r3-git) r3_git="$2"; shift 2 ;;
    -h|--help) usage ;;
    *) echo "bench_official: unknown argument: $1" >&2; usage ;;
  esac
done

case "$config" in
  large) : "${height:=378}" "${width:=504}" ;;
  small) : "${height:=210}" "${width:=280}" ;;
  *) echo "bench_official: --config must be large or small" >&2; exit 2 ;;
esac
case "$heap" in system|retain) ;; *) echo "bench_official: --heap must be system or retain" >&2; exit 2 ;; esac
case "$kv_mode" in all|dynamic) ;; *) echo "bench_official: --kv-cache-mode must be all or dynamic" >&2; exit 2 ;; esac

log() { echo "bench_official: $*" >&2; }

mkdir -p "$scratch"
scratch="$(cd "$scratch" && pwd)"

# --- 1a. the official code ---------------------------------------------------------------------
if [ -z "$r3_git" ] || ! git --git-dir="$r3_git" rev-parse --verify -q HEAD >/dev/null 2>&1; then
  cat >&2 <<EOF
bench_official: no git directory of the official R^3 code (got: '${r3_git}').
  Pass --r3-git DIR or set R3_GIT=DIR, where DIR is a git directory of github.com/KevinXu02/R3,
  e.g. from: git clone --bare https://github.com/KevinXu02/R3 DIR (the numbers in docs/model.md
  were taken at 3b59f2c).
  The official code is never stored in this repository; it is unpacked under $scratch/R3 at run time.
EOF
  exit 1
fi
commit="$(git --git-dir="$r3_git" rev-parse HEAD)"
if [ "$(cat "$scratch/R3/.commit" 2>/dev/null || true)" != "$commit" ]; then
  log "unpacking the official code at ${commit:0:7} into $scratch/R3"
  rm -rf "$scratch/R3"
  mkdir -p "$scratch/R3"
  git --git-dir="$r3_git" archive HEAD | tar -x -C "$scratch/R3"
  echo "$commit" >"$scratch/R3/.commit"
fi

# --- 1b. PyTorch 1.13 and friends, unpacked from Debian packages --------------------------------
packages=(python3-torch python3-numpy python3-typing-extensions python3-sympy python3-mpmath
  python3-omegaconf python3-antlr4 python3-psutil python3-astunparse python3-future python3-yaml
  python3-six)
if [ ! -e /usr/lib/x86_64-linux-gnu/libtorch.so.1.13 ]; then
  log "the system's libtorch1.13 is missing (python3-torch's libraries link to it); run scripts/setup.sh"
  exit 1
fi
stamp="$scratch/root/.packages"
if [ "$(cat "$stamp" 2>/dev/null || true)" != "${packages[*]}" ]; then
  log "downloading and unpacking ${packages[*]} into $scratch/root"
  rm -rf "$scratch/root" "$scratch/debs"
  mkdir -p "$scratch/root" "$scratch/debs"
  sandbox=()
  if [ "$(id -u)" -eq 0 ]; then sandbox=(-o APT::Sandbox::User=root); fi  # _apt cannot write here
  (cd "$scratch/debs" && apt-get "${sandbox[@]}" download "${packages[@]}" >&2) || {
    log "apt-get download failed (try apt-get update first)"
    exit 1
  }
  for deb in "$scratch"/debs/*.deb; do dpkg -x "$deb" "$scratch/root"; done
  echo "${packages[*]}" >"$stamp"
fi
site="$scratch/root/usr/lib/python3/dist-packages"
libdir="$scratch/root/usr/lib/x86_64-linux-gnu"
# Unpacked rather than installed, torch/lib's relative links (../../../../x86_64-linux-gnu/...)
# land in SCRATCH/root/usr/lib/x86_64-linux-gnu: point each one that dangles there at the system's
# file (libtorch1.13's libtorch*.so.1.13, libc10.so.1.13, libshm.so.1.13).
mkdir -p "$libdir"
while IFS= read -r link; do
  target="$(readlink "$link")"
  case "$target" in
    */x86_64-linux-gnu/*)
      name="${target##*/}"
      if [ -e "/usr/lib/x86_64-linux-gnu/$name" ] && [ ! -e "$libdir/$name" ]; then
        ln -sfn "/usr/lib/x86_64-linux-gnu/$name" "$libdir/$name"
      fi ;;
  esac
done < <(find "$site/torch" -xtype l)

# --- 1c. stand-ins (our own code) ----------------------------------------------------------------
standins="$scratch/standins"
rm -rf "$standins"
mkdir -p "$standins/einops" "$standins/addict" "$standins/torchvision/transforms"

cat >"$standins/einops/__init__.py" <<'PY'
"""Stand-in for einops, written for scripts/bench_official.sh: rearrange / repeat / reduce /
einsum over patterns of named axes, parenthesised groups, unit axes '1' and one '...'."""
import re

import torch

_TOKEN = re.compile(r"\.\.\.|\(|\)|[A-Za-z_][A-Za-z0-9_]*|\d+")


def _side(text):
    """A pattern side as a list of groups (each a list of axis names; [] is a unit axis)."""
    groups, cur = [], None
    for tok in _TOKEN.findall(text):
        if tok == "(":
            cur = []
        elif tok == ")":
            groups.append(cur)
            cur = None
        else:
            names = [] if tok.isdigit() else [tok]
            if tok.isdigit() and tok != "1":
                raise ValueError(f"einops stand-in: numeric axis {tok} not supported")
            if cur is None:
                groups.append(names)
            else:
                cur.extend(names)
    return groups


def _expand_ellipsis(groups, n_ell):
    out = []
    for g in groups:
        if g == ["..."]:
            out.extend([[f"...{i}"] for i in range(n_ell)])
        elif "..." in g:
            i = g.index("...")
            out.append(g[:i] + [f"...{k}" for k in range(n_ell)] + g[i + 1:])
        else:
            out.append(g)
    return out


def _prepare(x, pattern, sizes):
    left_text, right_text = pattern.split("->")
    left, right = _side(left_text), _side(right_text)
    n_ell = x.dim() - (len(left) - 1) if ["..."] in left else 0
    if ["..."] not in left and len(left) != x.dim():
        raise ValueError(f"einops stand-in: pattern {pattern!r} vs shape {tuple(x.shape)}")
    left, right = _expand_ellipsis(left, n_ell), _expand_ellipsis(right, n_ell)
    known = dict(sizes)
    for g, d in zip(left, x.shape):
        unknown = [n for n in g if n not in known]
        prod = 1
        for n in g:
            if n in known:
                prod *= known[n]
        if len(unknown) > 1:
            raise ValueError(f"einops stand-in: cannot split {g} of {pattern!r}")
        if unknown:
            known[unknown[0]] = d // prod
        elif prod != d:
            raise ValueError(f"einops stand-in: size mismatch in {pattern!r}")
    elems = [n for g in left for n in g]
    x = x.reshape([known[n] for n in elems])
    return x, elems, right, known


def _finish(x, elems, right, known):
    order = [n for g in right for n in g if n in elems]
    x = x.permute([elems.index(n) for n in order])
    new = [n for g in right for n in g if n not in elems]
    if new:
        flat = [n for g in right for n in g]
        shape = []
        for n in flat:
            shape.append(known[n] if n in elems else 1)
        x = x.reshape(shape).expand([known[n] for n in flat])
    out_shape = []
    for g in right:
        prod = 1
        for n in g:
            prod *= known[n]
        out_shape.append(prod)
    return x.reshape(out_shape)


def rearrange(tensor, pattern, **sizes):
    if isinstance(tensor, (list, tuple)):
        tensor = torch.stack(list(tensor))
    x, elems, right, known = _prepare(tensor, pattern, sizes)
    return _finish(x, elems, right, known)


def repeat(tensor, pattern, **sizes):
    x, elems, right, known = _prepare(tensor, pattern, sizes)
    return _finish(x, elems, right, known).contiguous()


def reduce(tensor, pattern, reduction, **sizes):
    x, elems, right, known = _prepare(tensor, pattern, sizes)
    keep = {n for g in right for n in g}
    dims = [i for i, n in enumerate(elems) if n not in keep]
    if dims:
        if reduction in ("mean", "sum", "prod"):
            x = getattr(torch, reduction)(x, dim=dims) if reduction != "prod" else _prod(x, dims)
        elif reduction in ("max", "min"):
            for d in sorted(dims, reverse=True):
                x = getattr(torch, reduction)(x, dim=d).values
        else:
            raise ValueError(f"einops stand-in: reduction {reduction!r}")
        elems = [n for n in elems if n in keep]
    return _finish(x, elems, right, known)


def _prod(x, dims):
    for d in sorted(dims, reverse=True):
        x = x.prod(dim=d)
    return x


def einsum(*args):
    *tensors, pattern = args
    if len(tensors) == 1 and isinstance(tensors[0], (list, tuple)):
        tensors = list(tensors[0])
    letters = {}

    def conv(side):
        out = []
        for tok in _TOKEN.findall(side):
            if tok == "...":
                out.append("...")
            else:
                if tok not in letters:
                    letters[tok] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"[len(letters)]
                out.append(letters[tok])
        return "".join(out)

    lhs, rhs = pattern.split("->")
    eq = ",".join(conv(s) for s in lhs.split(",")) + "->" + conv(rhs)
    return torch.einsum(eq, *tensors)
PY

cat >"$standins/addict/__init__.py" <<'PY'
"""Stand-in for addict, written for scripts/bench_official.sh: Dict is a dict whose keys are also
attributes; reading a missing key gives an empty Dict that joins its parent once written to."""
import copy


class Dict(dict):
    def __init__(self, *args, **kwargs):
        object.__setattr__(self, "_parent_link", None)
        super().__init__()
        for key, value in dict(*args, **kwargs).items():
            self[key] = self._convert(value)

    @classmethod
    def _convert(cls, value):
        if isinstance(value, dict) and not isinstance(value, Dict):
            return cls(value)
        if isinstance(value, list):
            return [cls._convert(v) for v in value]
        if isinstance(value, tuple):
            return type(value)(cls._convert(v) for v in value)
        return value

    def __missing__(self, key):
        child = Dict()
        object.__setattr__(child, "_parent_link", (self, key))
        return child

    def __setitem__(self, key, value):
        super().__setitem__(key, value)
        link = object.__getattribute__(self, "_parent_link")
        if link is not None:
            parent, name = link
            parent[name] = self
            object.__setattr__(self, "_parent_link", None)

    def __getattr__(self, name):
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)
        return self[name]

    def __setattr__(self, name, value):
        self[name] = value

    def __delattr__(self, name):
        try:
            del self[name]
        except KeyError as e:
            raise AttributeError(name) from e

    def __getstate__(self):
        return dict(self)

    def __setstate__(self, state):
        object.__setattr__(self, "_parent_link", None)
        self.update(state)

    def __reduce__(self):
        return (Dict, (dict(self),))

    def copy(self):
        return Dict(dict(self))

    def __deepcopy__(self, memo):
        return Dict({copy.deepcopy(k, memo): copy.deepcopy(v, memo) for k, v in self.items()})

    def to_dict(self):
        out = {}
        for key, value in self.items():
            out[key] = value.to_dict() if isinstance(value, Dict) else value
        return out

    def update(self, *args, **kwargs):
        for key, value in dict(*args, **kwargs).items():
            self[key] = self._convert(value)
PY

cat >"$standins/torchvision/__init__.py" <<'PY'
"""Stand-in for torchvision, written for scripts/bench_official.sh (transforms only)."""
from . import transforms  # noqa: F401

__version__ = "0.0-standin"
PY

cat >"$standins/torchvision/transforms/__init__.py" <<'PY'
"""Stand-in for torchvision.transforms, written for scripts/bench_official.sh: Normalize (per
channel (x - mean) / std over the -3 axis) and Compose."""
import torch


class Normalize:
    def __init__(self, mean, std, inplace=False):
        self.mean, self.std, self.inplace = list(mean), list(std), inplace

    def __call__(self, tensor):
        mean = torch.as_tensor(self.mean, dtype=tensor.dtype, device=tensor.device).view(-1, 1, 1)
        std = torch.as_tensor(self.std, dtype=tensor.dtype, device=tensor.device).view(-1, 1, 1)
        if self.inplace:
            return tensor.sub_(mean).div_(std)
        return tensor.sub(mean).div(std)

    forward = __call__


class Compose:
    def __init__(self, transforms):
        self.transforms = list(transforms)

    def __call__(self, x):
        for t in self.transforms:
            x = t(x)
        return x
PY

# --- 2. run the driver -----------------------------------------------------------------------------
export PYTHONPATH="$scratch/R3:$standins:$site"
export LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export PYTHONDONTWRITEBYTECODE=1
if [ -n "$blas_threads" ]; then export OPENBLAS_NUM_THREADS="$blas_threads"; fi
if [ "$heap" = retain ]; then
  export GLIBC_TUNABLES="glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=1073741824"
else
  unset GLIBC_TUNABLES
fi

args=(--config "$config" --height "$height" --width "$width" --frames "$frames" --warmup "$warmup"
  --clip-frames "$clip_frames" --kv-cache-mode "$kv_mode" --threads "$threads" --heap "$heap"
  --r3-commit "$commit")
cd "$scratch/R3"
exec env PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 "$here/bench_official.py" "${args[@]}"
