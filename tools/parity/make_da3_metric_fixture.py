#!/usr/bin/env python3
"""Make the DA3 metric-depth parity fixture `da3_metric_tiny_a` (and the DA3METRIC-LARGE key list).

What it writes
--------------
* ``--out DIR`` (normally ``tests/data/parity/da3_metric_tiny_a``):
  ``weights.safetensors``, ``inputs.safetensors``, ``outputs.safetensors``, ``config.json``,
  ``model.json`` and ``README.md`` for a tiny random-weight DepthAnything3Net that follows the code
  path of ``da3metric-large.yaml`` (DinoV2 backbone with no camera token / no alternating attention /
  no qk-norm / no RoPE / no cat_token, DPT head with a 1-channel ``exp`` depth branch and a ReLU sky
  branch, no camera decoder, so the forward ends in ``_process_mono_sky_estimation``).
* ``--keys-tsv FILE`` (normally ``tests/data/parity/da3_metric_large_keys.tsv``): every state-dict key
  of the real DA3METRIC-LARGE network (built from the official ``configs/da3metric-large.yaml``,
  random init), prefixed ``model.``, with shape, dtype and storage.

Everything the fixture contains is data produced by running the official Depth Anything 3 code
(https://github.com/ByteDance-Seed/Depth-Anything-3, Apache-2.0, (c) ByteDance Ltd. and Meta for the
DINOv2 parts). This script contains no official code: it imports it at run time from ``--da3-src``.

Requirements
------------
* torch (tested with Debian 12's python3-torch 1.13.1, CPU) and numpy, omegaconf (+ antlr4), PyYAML.
* The official DA3 ``src`` folder (``--da3-src``), i.e. the folder that holds ``depth_anything_3/``.
* Stand-ins, on PYTHONPATH, for packages the official import chain wants at module level but that the
  metric forward does not need beyond what is listed here (none are part of this repository):
    - ``einops``: ``rearrange`` for pure reshape/permute patterns with parenthesised groups and
      keyword sizes (e.g. ``"b s c h w -> (b s) c h w"``, ``"(b s) n c -> b s n c"``); ``repeat`` and
      ``einsum`` only need to exist (they are imported, never called on this path).
    - ``addict``: ``Dict``, a dict subclass with attribute get/set/delete (nested dicts converted).
  torch < 2.0 has no ``F.scaled_dot_product_attention``; this script installs a plain math version
  (softmax((q*scale) @ k^T [+ mask]) @ v, bool masks as -inf) when it is missing. No mask is used here.

Command line used for the committed files (from the repository root, torch/stand-ins on PYTHONPATH)::

    PYTHONPATH=<debian torch dist-packages>:<stubs>:<DA3 checkout>/src \\
    nice -n 10 python3 tools/parity/make_da3_metric_fixture.py \\
        --da3-src <DA3 checkout>/src \\
        --out tests/data/parity/da3_metric_tiny_a \\
        --keys-tsv tests/data/parity/da3_metric_large_keys.tsv

The output is deterministic (seeded generators, 1 CPU thread): running it twice gives identical bytes.
"""

import argparse
import copy
import gzip
import hashlib
import json
import math
import os
import struct
import subprocess
import sys

CASE = "da3_metric_tiny_a"
SEED_WEIGHTS = 0
SEED_INPUTS = 1
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
SKY_THRESHOLD = 0.3  # DepthAnything3Net._process_mono_sky_estimation -> compute_sky_mask(threshold=0.3)
SKY_QUANTILE = 0.99
TARGET_MEDIAN_DEPTH = 2.0
TARGET_SKY_FRACTION = (0.25, 0.35)  # window searched for the sky-bias threshold (both inputs together)

TINY = dict(
    embed_dim=64, depth=6, num_heads=4, mlp_ratio=4, patch_size=14, grid=8,
    out_layers=[1, 3, 4, 5], features=32, out_channels=[16, 32, 64, 64],
)
SHAPE_MAIN = (1, 3, 3, 98, 126)     # 7 x 9 patches: pos_embed bicubic interpolation runs
SHAPE_SQUARE = (1, 2, 3, 112, 112)  # 8 x 8 patches == pos_embed grid: interpolation skipped


# ----------------------------------------------------------------------------- small utilities
def write_safetensors(path, tensors, metadata):
    """tensors: list of (name, torch.Tensor) in the order to store; all written as F32."""
    import numpy as np
    header, blobs, off = {}, [], 0
    for name, t in tensors:
        a = np.ascontiguousarray(t.detach().cpu().float().numpy()).astype("<f4")
        b = a.tobytes()
        header[name] = {"dtype": "F32", "shape": list(a.shape), "data_offsets": [off, off + len(b)]}
        blobs.append(b)
        off += len(b)
    header["__metadata__"] = {k: str(v) for k, v in metadata.items()}
    h = json.dumps(header, separators=(",", ":")).encode("utf-8")
    h += b" " * ((-len(h)) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        for b in blobs:
            f.write(b)


def write_text(path, text):
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def sha256_file(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def install_sdpa_fallback(torch):
    F = torch.nn.functional
    if hasattr(F, "scaled_dot_product_attention"):
        return False

    def sdpa(q, k, v, attn_mask=None, dropout_p=0.0, is_causal=False, scale=None):
        assert dropout_p == 0.0 and not is_causal
        s = (q.shape[-1] ** -0.5) if scale is None else scale
        a = (q * s) @ k.transpose(-2, -1)
        if attn_mask is not None:
            if attn_mask.dtype == torch.bool:
                a = a.masked_fill(~attn_mask, float("-inf"))
            else:
                a = a + attn_mask
        return a.softmax(dim=-1) @ v

    F.scaled_dot_product_attention = sdpa
    return True


def torch_package_label(torch):
    """Debian package version if torch came from a Debian python3-torch tree (deterministic)."""
    base = os.path.dirname(os.path.dirname(os.path.abspath(torch.__file__)))  # .../dist-packages
    cl = os.path.join(base, "..", "..", "..", "share", "doc", "python3-torch", "changelog.Debian.gz")
    try:
        with gzip.open(cl, "rt") as f:
            first = f.readline()
        return "debian python3-torch " + first.split("(")[1].split(")")[0]
    except Exception:
        return "unknown packaging"


def git_head(git_dir):
    try:
        return subprocess.check_output(["git", "--git-dir", git_dir, "rev-parse", "HEAD"],
                                       text=True, stderr=subprocess.DEVNULL).strip()
    except Exception:
        return "unknown"


# ----------------------------------------------------------------------------- model building
def build_tiny(torch, nn):
    from depth_anything_3.model.da3 import DepthAnything3Net
    from depth_anything_3.model.dinov2.dinov2 import DinoV2
    from depth_anything_3.model.dinov2.vision_transformer import DinoVisionTransformer
    from depth_anything_3.model.dpt import DPT

    # The official DinoV2 wrapper, with its encoder swapped for a tiny one. DinoV2.__init__ only
    # stores these attributes and calls vit_large(img_size=518, patch_size=14, ffn_layer="mlp",
    # alt_start, qknorm_start, rope_start, cat_token); vit_large adds embed_dim, depth, num_heads,
    # mlp_ratio=4, num_register_tokens=0 and leaves everything else at DinoVisionTransformer's
    # defaults (init_values=1.0 layerscale, block_fn=Block, qkv/proj/ffn bias True, drop_path 0,
    # interpolate_offset 0.1, interpolate_antialias False, rope_freq 100).
    backbone = DinoV2.__new__(DinoV2)
    nn.Module.__init__(backbone)
    backbone.name = "vitl"
    backbone.out_layers = list(TINY["out_layers"])
    backbone.alt_start, backbone.qknorm_start, backbone.rope_start = -1, -1, -1
    backbone.cat_token = False
    backbone.pretrained = DinoVisionTransformer(
        img_size=TINY["patch_size"] * TINY["grid"],
        patch_size=TINY["patch_size"],
        embed_dim=TINY["embed_dim"],
        depth=TINY["depth"],
        num_heads=TINY["num_heads"],
        mlp_ratio=TINY["mlp_ratio"],
        num_register_tokens=0,
        ffn_layer="mlp",
        alt_start=-1,
        qknorm_start=-1,
        rope_start=-1,
        cat_token=False,
    )
    head = DPT(
        dim_in=TINY["embed_dim"],
        patch_size=TINY["patch_size"],
        output_dim=1,
        features=TINY["features"],
        out_channels=list(TINY["out_channels"]),
    )
    return DepthAnything3Net(net=backbone, head=head)


def init_weights(torch, nn, model, gen):
    """Seeded random init; every parameter is touched, in named_parameters() order."""
    layernorm_params = set()
    for mname, m in model.named_modules():
        if isinstance(m, nn.LayerNorm):
            for pname, _ in m.named_parameters(recurse=False):
                layernorm_params.add(f"{mname}.{pname}" if mname else pname)
    rules = {}
    with torch.no_grad():
        for name, p in model.named_parameters():
            z = torch.randn(p.shape, generator=gen, dtype=torch.float32)
            if name.endswith("cls_token") or name.endswith("pos_embed"):
                v, r = 0.5 * z, "N(0, 0.5^2)"
            elif name in layernorm_params and name.endswith(".weight"):
                v, r = 1.0 + 0.1 * z, "LayerNorm weight 1 + N(0, 0.1^2)"
            elif name in layernorm_params and name.endswith(".bias"):
                v, r = 0.05 * z, "LayerNorm bias N(0, 0.05^2)"
            elif name.endswith(".gamma"):
                v, r = 0.5 + 0.1 * z, "LayerScale gamma N(0.5, 0.1^2)"
            elif p.dim() >= 2:
                v, r = z / math.sqrt(p[0].numel()), "N(0, 1/fan_in), fan_in = weight[0].numel()"
            elif p.dim() == 1 and name.endswith(".bias"):
                v, r = 0.02 * z, "bias N(0, 0.02^2)"
            else:
                raise RuntimeError(f"no init rule for {name} {tuple(p.shape)}")
            p.copy_(v)
            rules[name] = r
    return rules


# ----------------------------------------------------------------------------- inputs
def smooth_canvas(torch, F, gen, h, w):
    """Structured smooth random RGB canvas in [0, 1]: multi-octave smooth noise, a vertical
    gradient, and a few flat-coloured rectangles/discs (edges)."""
    img = torch.zeros(3, h, w)
    for octave, cells in enumerate((3, 6, 12, 24)):
        g = torch.rand(1, 3, cells, cells, generator=gen)
        img += F.interpolate(g, size=(h, w), mode="bicubic", align_corners=False)[0] / (2 ** octave)
    img = img / 1.875
    ys = torch.linspace(0, 1, h).view(1, h, 1)
    img = 0.7 * img + 0.3 * (1.0 - ys) * torch.tensor([0.6, 0.8, 1.0]).view(3, 1, 1)
    yy, xx = torch.meshgrid(torch.arange(h, dtype=torch.float32),
                            torch.arange(w, dtype=torch.float32), indexing="ij")
    for _ in range(6):
        c = torch.rand(3, generator=gen).view(3, 1, 1)
        cy, cx = float(torch.rand(1, generator=gen)) * h, float(torch.rand(1, generator=gen)) * w
        ry = 6 + float(torch.rand(1, generator=gen)) * h / 5
        rx = 6 + float(torch.rand(1, generator=gen)) * w / 5
        if float(torch.rand(1, generator=gen)) < 0.5:
            m = ((yy - cy).abs() < ry) & ((xx - cx).abs() < rx)
        else:
            m = ((yy - cy) / ry) ** 2 + ((xx - cx) / rx) ** 2 < 1.0
        img = torch.where(m[None], 0.5 * img + 0.5 * c, img)
    img += 0.03 * torch.randn(3, h, w, generator=gen)  # fine texture
    return img.clamp(0.0, 1.0)


def make_views(torch, F, gen, shape, shift):
    B, S, C, H, W = shape
    canvas = smooth_canvas(torch, F, gen, H + shift * (S - 1), W + 2 * shift * (S - 1))
    views = [canvas[:, s * shift: s * shift + H, 2 * s * shift: 2 * s * shift + W] for s in range(S)]
    raw = torch.stack(views)[None].contiguous()  # (1, S, 3, H, W) in [0, 1]
    mean = torch.tensor(IMAGENET_MEAN).view(1, 1, 3, 1, 1)
    std = torch.tensor(IMAGENET_STD).view(1, 1, 3, 1, 1)
    return ((raw - mean) / std).contiguous()


# ----------------------------------------------------------------------------- running
def run_case(torch, model, images):
    """Official forward + the pieces it is made of. Returns a dict of tensors and stats."""
    H, W = images.shape[-2:]
    logits = {}
    hooks = [
        model.head.scratch.output_conv2.register_forward_hook(
            lambda m, i, o: logits.__setitem__("depth", o.detach().clone())),
        model.head.scratch.sky_output_conv2.register_forward_hook(
            lambda m, i, o: logits.__setitem__("sky", o.detach().clone())),
    ]
    with torch.no_grad():
        feats, aux = model.backbone(images, cam_token=None, export_feat_layers=[],
                                    ref_view_strategy="saddle_balanced")
        head_out = model.head(feats, H, W, patch_start_idx=0)
        head_logits = dict(logits)
        out = model(images)  # DepthAnything3Net.forward, all defaults
    for h in hooks:
        h.remove()
    assert set(out.keys()) == {"depth", "sky", "aux"}, sorted(out.keys())
    assert len(out.aux) == 0 and len(aux) == 0
    assert torch.equal(out.sky, head_out.sky)
    sky = head_out.sky
    non_sky = sky < SKY_THRESHOLD
    n_sky, n_non = int((~non_sky).sum()), int(non_sky.sum())
    assert n_sky > 10 and n_non > 10 and n_non <= 100000, (n_sky, n_non)
    q = torch.quantile(head_out.depth[non_sky], SKY_QUANTILE)
    assert torch.equal(out.depth[non_sky], head_out.depth[non_sky])
    assert bool((out.depth[~non_sky] == q).all())
    res = {
        "depth": out.depth, "depth_head": head_out.depth, "sky": sky,
        "sky_max_depth": q.reshape(1),
    }
    for L, f in zip(model.backbone.out_layers, feats):
        res[f"feat_{L}"] = f[0]
    for k, v in res.items():
        assert v.dtype == torch.float32 and bool(torch.isfinite(v).all()), k
    return res, head_logits, q.dtype


def stats_of(torch, res):
    sky, d, dh = res["sky"], res["depth"], res["depth_head"]
    sky_mask = sky >= SKY_THRESHOLD
    return {
        "pixels": int(sky.numel()),
        "sky_pixels": int(sky_mask.sum()),
        "sky_fraction": round(float(sky_mask.float().mean()), 4),
        "sky_fraction_per_view": [round(float(sky_mask[0, s].float().mean()), 4)
                                  for s in range(sky.shape[1])],
        "sky_max_depth": float(res["sky_max_depth"][0]),
        "sky_margin_min_abs_sky_minus_0.3": float((sky - SKY_THRESHOLD).abs().min()),
        "depth_head_min": float(dh.min()), "depth_head_median": float(dh.median()),
        "depth_head_max": float(dh.max()),
        "depth_min": float(d.min()), "depth_median": float(d.median()), "depth_max": float(d.max()),
        "sky_max_value": float(sky.max()),
    }


def maxdiff(torch, a, b):
    return {k: float((a[k].double() - b[k].double()).abs().max()) for k in a}


# ----------------------------------------------------------------------------- keys TSV
def write_large_keys(torch, da3_src, path):
    from depth_anything_3.cfg import create_object, load_config
    cfg_path = os.path.join(da3_src, "depth_anything_3", "configs", "da3metric-large.yaml")
    torch.manual_seed(0)
    net = create_object(load_config(cfg_path))
    sd = net.state_dict()
    rows, n_stored, n_params = [], 0, 0
    # tied = same storage as an earlier key; safetensors' save_model keeps the alphabetically first
    groups = {}
    for k, t in sd.items():
        groups.setdefault((t.data_ptr(), tuple(t.shape), t.dtype), []).append(k)
    stored_of = {}
    for ks in groups.values():
        keep = sorted(ks)[0]
        for k in ks:
            stored_of[k] = keep
    for k, t in sd.items():
        shape = "[" + ",".join(str(s) for s in t.shape) + "]"
        assert t.dtype == torch.float32, (k, t.dtype)
        if stored_of[k] == k:
            storage = "stored"
            n_stored += 1
            n_params += t.numel()
        else:
            storage = "tied=model." + stored_of[k]
        rows.append(f"model.{k}\t{shape}\tF32\t{storage}")
    lines = [
        "# DA3METRIC-LARGE (da3metric-large.yaml) state-dict keys as produced by the official code, "
        "prefixed 'model.' as in the checkpoint files.",
        "# columns: key<TAB>shape<TAB>dtype<TAB>storage ; storage = 'stored' (a tensor in "
        "model.safetensors) or 'tied=<stored key>' (same tensor, not stored)",
        f"# {len(sd)} state-dict entries, {n_stored} stored tensors, {n_params} parameters",
    ]
    write_text(path, "\n".join(lines + rows) + "\n")
    bb = net.backbone.pretrained
    info = {
        "entries": len(sd), "stored": n_stored, "params": n_params,
        "tied": {k: v for k, v in stored_of.items() if k != v},
        "block_norm_eps": bb.blocks[0].norm1.eps, "final_norm_eps": bb.norm.eps,
        "pos_embed_shape": list(bb.pos_embed.shape),
        "keys": list(sd.keys()),
        "head_norm_is_identity": isinstance(net.head.norm, torch.nn.Identity),
    }
    del net, sd
    return info


# ----------------------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--da3-src", required=True, help="official DA3 'src' folder (holds depth_anything_3/)")
    ap.add_argument("--out", required=True, help="case directory to write")
    ap.add_argument("--keys-tsv", default=None, help="where to write the DA3METRIC-LARGE key list")
    ap.add_argument("--da3-git-dir", default="/work/.mirror/ByteDance-Seed+Depth-Anything-3/repo",
                    help="git dir of the DA3 checkout, only to record its HEAD commit")
    args = ap.parse_args()

    da3_src = os.path.abspath(args.da3_src)
    if da3_src not in sys.path:
        sys.path.insert(0, da3_src)
    import torch
    import torch.nn as nn
    import torch.nn.functional as F

    torch.set_num_threads(1)
    sdpa_patched = install_sdpa_fallback(torch)
    torch.manual_seed(SEED_WEIGHTS)  # module construction draws from the global RNG; overwritten below

    from depth_anything_3.model.dinov2.layers.attention import Attention

    model = build_tiny(torch, nn)
    model.eval()
    gen = torch.Generator().manual_seed(SEED_WEIGHTS)
    init_rules = init_weights(torch, nn, model, gen)

    gin = torch.Generator().manual_seed(SEED_INPUTS)
    images = make_views(torch, F, gin, SHAPE_MAIN, shift=5)
    images_square = make_views(torch, F, gin, SHAPE_SQUARE, shift=7)

    # --- calibrate the two last biases on the inputs (both inputs together)
    logit_d, logit_s = [], []
    for x in (images, images_square):
        cap = {}
        hk = [model.head.scratch.output_conv2.register_forward_hook(
                  lambda m, i, o: cap.__setitem__("d", o.detach().clone())),
              model.head.scratch.sky_output_conv2.register_forward_hook(
                  lambda m, i, o: cap.__setitem__("s", o.detach().clone()))]
        with torch.no_grad():
            feats, _ = model.backbone(x, cam_token=None, export_feat_layers=[])
            model.head(feats, x.shape[-2], x.shape[-1], patch_start_idx=0)
        for h in hk:
            h.remove()
        logit_d.append(cap["d"].flatten())
        logit_s.append(cap["s"].flatten())
    ld, ls = torch.cat(logit_d).double(), torch.cat(logit_s).double()
    b_d = model.head.scratch.output_conv2[2].bias
    b_s = model.head.scratch.sky_output_conv2[2].bias
    delta_d = math.log(TARGET_MEDIAN_DEPTH) - float(ld.median())
    srt, _ = torch.sort(ls)
    n = srt.numel()
    lo_i, hi_i = int(n * (1 - TARGET_SKY_FRACTION[1])), int(n * (1 - TARGET_SKY_FRACTION[0]))
    gaps = srt[lo_i + 1: hi_i + 1] - srt[lo_i: hi_i]
    j = int(torch.argmax(gaps)) + lo_i
    thr = 0.5 * float(srt[j] + srt[j + 1])  # logits above thr become sky
    delta_s = SKY_THRESHOLD - thr
    with torch.no_grad():
        b_d.add_(delta_d)
        b_s.add_(delta_s)
    calib = {
        "head.scratch.output_conv2.2.bias": {
            "rule": f"add log({TARGET_MEDIAN_DEPTH}) - median(depth logits over both inputs)",
            "delta": delta_d, "value": float(b_d[0])},
        "head.scratch.sky_output_conv2.2.bias": {
            "rule": "add 0.3 - t, t = midpoint of the widest gap between consecutive sorted sky logits "
                    f"(both inputs) with sky fraction in {list(TARGET_SKY_FRACTION)}",
            "delta": delta_s, "value": float(b_s[0]), "logit_gap": float(gaps.max())},
    }

    # --- reference runs
    torch.set_num_threads(1)
    res_a, _, qdtype = run_case(torch, model, images)
    res_b, _, _ = run_case(torch, model, images_square)
    ra2, _, _ = run_case(torch, model, images)  # rerun: bitwise
    assert all(torch.equal(res_a[k], ra2[k]) for k in res_a)
    st_a, st_b = stats_of(torch, res_a), stats_of(torch, res_b)
    for st in (st_a, st_b):
        assert 0.15 <= st["sky_fraction"] <= 0.45, st

    # --- spreads: 2 threads, and fp64 with the same weights
    torch.set_num_threads(2)
    r2a, _, _ = run_case(torch, model, images)
    r2b, _, _ = run_case(torch, model, images_square)
    torch.set_num_threads(1)
    d_threads = {**maxdiff(torch, res_a, r2a), **{"square/" + k: v for k, v in maxdiff(torch, res_b, r2b).items()}}
    m64 = copy.deepcopy(model).double()
    with torch.no_grad():
        o64a, o64b = m64(images.double()), m64(images_square.double())
    d_fp64 = {
        "depth": float((o64a.depth - res_a["depth"].double()).abs().max()),
        "sky": float((o64a.sky - res_a["sky"].double()).abs().max()),
        "square/depth": float((o64b.depth - res_b["depth"].double()).abs().max()),
        "square/sky": float((o64b.sky - res_b["sky"].double()).abs().max()),
        "depth_rel": float(((o64a.depth - res_a["depth"].double()) / o64a.depth).abs().max()),
        "square/depth_rel": float(((o64b.depth - res_b["depth"].double()) / o64b.depth).abs().max()),
    }
    assert torch.equal(o64a.sky < SKY_THRESHOLD, res_a["sky"] < SKY_THRESHOLD)
    assert torch.equal(o64b.sky < SKY_THRESHOLD, res_b["sky"] < SKY_THRESHOLD)
    with torch.no_grad():
        f64a, _ = m64.backbone(images.double(), export_feat_layers=[])
        f64b, _ = m64.backbone(images_square.double(), export_feat_layers=[])
    d_fp64["feat_*"] = max(float((f[0] - res_a[f"feat_{L}"].double()).abs().max())
                           for L, f in zip(model.backbone.out_layers, f64a))
    d_fp64["square/feat_*"] = max(float((f[0] - res_b[f"feat_{L}"].double()).abs().max())
                                  for L, f in zip(model.backbone.out_layers, f64b))
    del m64

    # --- eps values, read from the built modules
    bb = model.backbone.pretrained
    block_eps = {m.eps for n_, m in bb.named_modules() if isinstance(m, nn.LayerNorm) and n_.startswith("blocks.")}
    assert len(block_eps) == 1
    block_norm_eps = block_eps.pop()
    final_norm_eps = bb.norm.eps
    qk_norm_eps = Attention(TINY["embed_dim"], num_heads=TINY["num_heads"], qk_norm=True).q_norm.eps
    assert isinstance(model.head.norm, nn.Identity)

    # --- write
    os.makedirs(args.out, exist_ok=True)
    meta = {
        "case": CASE,
        "format": "DA3 metric tiny parity fixture, see README.md and ../README.md",
        "producer": f"official DA3 PyTorch code (random weights), torch {torch.__version__} CPU fp32",
    }
    sd = model.state_dict()
    ptrs = {}
    for k, t in sd.items():
        ptrs.setdefault(t.data_ptr(), []).append(k)
    assert all(len(v) == 1 for v in ptrs.values()), "tied parameters in the tiny model"
    write_safetensors(os.path.join(args.out, "weights.safetensors"),
                      [("model." + k, t) for k, t in sd.items()], {**meta, "tied": "{}"})
    write_safetensors(os.path.join(args.out, "inputs.safetensors"),
                      [("images", images), ("images_square", images_square)], meta)
    out_keys = ["depth", "depth_head", "sky", "sky_max_depth"] + [f"feat_{L}" for L in TINY["out_layers"]]
    write_safetensors(os.path.join(args.out, "outputs.safetensors"),
                      [(k, res_a[k]) for k in out_keys] + [("square/" + k, res_b[k]) for k in out_keys], meta)

    model_json = {
        "family": "da3_mono",
        "backbone": {
            "embed_dim": TINY["embed_dim"], "depth": TINY["depth"], "num_heads": TINY["num_heads"],
            "mlp_ratio": float(TINY["mlp_ratio"]), "patch_size": TINY["patch_size"],
            "pos_embed_grid": TINY["grid"], "alt_start": -1, "qknorm_start": -1, "rope_start": -1,
            "rope_freq": 100.0, "cat_token": False, "out_layers": list(TINY["out_layers"]),
            "block_norm_eps": block_norm_eps, "final_norm_eps": final_norm_eps, "qk_norm_eps": qk_norm_eps,
        },
        "head": {"features": TINY["features"], "out_channels": list(TINY["out_channels"]),
                 "last_features": 32, "ray_branch": False},
        "camera": {"decoder": "none"},
        "weights_prefix": "model.",
    }
    write_text(os.path.join(args.out, "model.json"), json.dumps(model_json, indent=2) + "\n")

    n_params = sum(t.numel() for t in sd.values())
    src_files = ["model/da3.py", "model/dpt.py", "model/dinov2/dinov2.py",
                 "model/dinov2/vision_transformer.py", "model/dinov2/layers/block.py",
                 "model/dinov2/layers/attention.py", "model/dinov2/layers/mlp.py",
                 "model/dinov2/layers/layer_scale.py", "model/dinov2/layers/patch_embed.py",
                 "model/utils/head_utils.py", "utils/alignment.py", "configs/da3metric-large.yaml"]
    src_sha = {f: sha256_file(os.path.join(da3_src, "depth_anything_3", f)) for f in src_files}
    commit = git_head(args.da3_git_dir)

    keys_info = None
    if args.keys_tsv:
        keys_info = write_large_keys(torch, da3_src, args.keys_tsv)
        assert keys_info["block_norm_eps"] == block_norm_eps and keys_info["final_norm_eps"] == final_norm_eps
        assert keys_info["head_norm_is_identity"]
        # same key set as the tiny model, modulo the block count
        norm_key = lambda k: ".".join("N" if (p.isdigit() and i > 0 and k.split(".")[i - 1] == "blocks") else p
                                      for i, p in enumerate(k.split(".")))
        assert {norm_key(k) for k in keys_info["keys"]} == {norm_key(k) for k in sd.keys()}

    config = {
        "case": CASE,
        "about": "Tiny random-weight DepthAnything3Net on the code path of da3metric-large.yaml (DA3METRIC-LARGE): "
                 "DinoV2 backbone (alt_start/qknorm_start/rope_start -1, cat_token False) + DPT head (exp depth, "
                 "ReLU sky), no camera decoder/encoder; the forward ends with _process_mono_sky_estimation. "
                 "'_doc' explains the fields. Weights: weights.safetensors (keys prefixed 'model.').",
        "seed": {"weights": SEED_WEIGHTS, "inputs": SEED_INPUTS},
        "backbone": {
            "type": "DinoVisionTransformer (DA3-modified DINOv2) inside the DinoV2 wrapper, keys backbone.pretrained.*",
            "name": "vitl (as in da3metric-large.yaml; only the dimensions are shrunk)",
            "embed_dim": TINY["embed_dim"], "depth": TINY["depth"], "num_heads": TINY["num_heads"],
            "head_dim": TINY["embed_dim"] // TINY["num_heads"], "mlp_ratio": TINY["mlp_ratio"],
            "mlp_hidden_dim": TINY["embed_dim"] * TINY["mlp_ratio"],
            "ffn": "Mlp fc1-GELU(erf)-fc2", "qkv_bias": True, "proj_bias": True, "ffn_bias": True,
            "patch_size": TINY["patch_size"], "in_chans": 3, "img_size": TINY["patch_size"] * TINY["grid"],
            "pos_embed_grid": [TINY["grid"], TINY["grid"]], "pos_embed_tokens": 1 + TINY["grid"] ** 2,
            "pos_embed_interpolation": {
                "mode": "bicubic (A=-0.75)", "align_corners": False, "antialias": False,
                "interpolate_offset": 0.1,
                "scale_factor": "((h+0.1)/grid, (w+0.1)/grid), h=H/14 rows, w=W/14 cols; the scale factor "
                                "(not the size ratio) is what maps output to input coordinates",
                "skipped_when": "h*w == grid*grid and H == W",
                "cls_pos_embed": "added unchanged",
            },
            "num_register_tokens": 0, "cls_token": True, "camera_token": False, "layerscale": True,
            "init_values": 1.0, "drop_path": 0.0, "block_chunks": 1,
            "alt_start": -1, "qknorm_start": -1, "rope_start": -1, "rope_freq": 100.0, "cat_token": False,
            "out_layers": list(TINY["out_layers"]),
            "attention": "all blocks per-frame (no global attention), no RoPE, no qk-norm",
            "block_norm_eps": block_norm_eps, "final_norm_eps": final_norm_eps, "qk_norm_eps": qk_norm_eps,
            "head_input": "final_norm(x) of each out layer, patch tokens only (token 0 = cls dropped)",
        },
        "head": {
            "type": "DPT", "dim_in": TINY["embed_dim"], "features": TINY["features"],
            "out_channels": list(TINY["out_channels"]), "patch_size": TINY["patch_size"], "output_dim": 1,
            "activation": "exp", "use_sky_head": True, "sky_activation": "relu", "norm_type": "idt (head.norm = Identity, no weights)",
            "pos_embed": False, "down_ratio": 1, "use_ln_for_heads": False, "head_features_1": TINY["features"],
            "head_features_2": 32,
            "resize_layers": ["ConvT k4 s4", "ConvT k2 s2", "Identity", "Conv k3 s2 p1"],
            "fusion": "refinenet4(l4)->size l3, refinenet3(.,l3)->size l2, refinenet2(.,l2)->size l1, refinenet1(.,l1)->x2; "
                      "bilinear align_corners=True",
            "final_upsample": "output_conv1 then bilinear align_corners=True to (H, W)",
            "frame_chunk_size": 8,
        },
        "sky_step": {
            "function": "DepthAnything3Net._process_mono_sky_estimation",
            "non_sky": "sky < 0.3", "skip_if": "non_sky.sum() <= 10 or (~non_sky).sum() <= 10",
            "quantile": "torch.quantile(depth[non_sky], 0.99) over the whole batch (all views together), linear "
                        "interpolation, float32; random subsample to 100000 only if more non-sky pixels (not the case here)",
            "assign": "depth[~non_sky] = quantile",
        },
        "input": {"images": list(SHAPE_MAIN), "images_square": list(SHAPE_SQUARE),
                  "patch_grid": {"images": [SHAPE_MAIN[3] // 14, SHAPE_MAIN[4] // 14],
                                 "images_square": [SHAPE_SQUARE[3] // 14, SHAPE_SQUARE[4] // 14]},
                  "normalization": {"mean": list(IMAGENET_MEAN), "std": list(IMAGENET_STD)},
                  "content": "shifted crops of a smooth random canvas (multi-octave bicubic noise, vertical gradient, "
                             "flat rectangles/discs, small noise) in [0,1], then ImageNet-normalized"},
        "init": {
            "order": "torch.Generator seeded with seed.weights; one randn per parameter in named_parameters() order",
            "rules": sorted(set(init_rules.values())),
            "calibrated_biases": calib,
        },
        "run": {
            "call": "DepthAnything3Net.forward(images) with defaults (no extrinsics/intrinsics, export_feat_layers=[], "
                    "ref_view_strategy='saddle_balanced' unused); model.eval(), torch.no_grad(), fp32, 1 CPU thread",
            "depth_head": "model.head(feats, H, W, patch_start_idx=0) on feats = model.backbone(images, cam_token=None, "
                          "export_feat_layers=[])",
            "torch": torch.__version__, "torch_package": torch_package_label(torch),
            "sdpa": "math fallback installed (torch has no F.scaled_dot_product_attention)" if sdpa_patched
                    else "torch F.scaled_dot_product_attention",
            "quantile_dtype": str(qdtype).replace("torch.", ""),
        },
        "code": {"repository": "https://github.com/ByteDance-Seed/Depth-Anything-3", "commit": commit,
                 "license": "Apache-2.0", "source_sha256": src_sha},
        "size": {"params": n_params, "state_dict_entries": len(sd), "tied": 0},
        "stats": {"images": st_a, "images_square": st_b,
                  "max_abs_diff_1_vs_2_threads": d_threads, "max_abs_diff_fp32_vs_fp64": d_fp64},
        "_doc": {
            "outputs": "depth = forward's final depth (after the sky step); depth_head = DPT exp depth before it; sky = "
                       "ReLU sky map; sky_max_depth = the 0.99 quantile written into sky pixels; feat_<L> = normalized "
                       "patch tokens of out layer L fed to the head (B,S,h*w,C), row-major patches. square/* = same for "
                       "images_square (8x8 patches, pos_embed used as is).",
            "out_layers": "block indices whose outputs (after the backbone's final LayerNorm) feed the 4 DPT stages",
            "eps": "LayerNorm eps values as built: blocks' norm1/norm2 get ln_eps=1e-6 from Block; the final norm is "
                   "nn.LayerNorm(embed_dim) with the default 1e-5; q/k norms (unused here) would be nn.LayerNorm(head_dim), 1e-5",
            "stats": "sky_fraction = share of pixels with sky >= 0.3 (set to the quantile); sky_margin = min |sky - 0.3|",
        },
    }
    write_text(os.path.join(args.out, "config.json"), json.dumps(config, indent=2) + "\n")

    files = ["config.json", "model.json", "weights.safetensors", "inputs.safetensors", "outputs.safetensors"]
    sizes = {f: os.path.getsize(os.path.join(args.out, f)) for f in files}
    write_text(os.path.join(args.out, "README.md"),
               make_readme(torch, config, model_json, sizes, st_a, st_b, d_threads, d_fp64, keys_info, commit))
    print(json.dumps({"sizes": sizes, "images": st_a, "images_square": st_b,
                      "threads": d_threads, "fp64": d_fp64, "calib": calib,
                      "keys": None if keys_info is None else {k: keys_info[k] for k in ("entries", "stored", "params", "tied", "pos_embed_shape")}},
                     indent=1))


def fmt(x):
    return f"{x:.3g}" if isinstance(x, float) else str(x)


def make_readme(torch, config, mj, sizes, st_a, st_b, d_thr, d64, keys_info, commit):
    bb = mj["backbone"]
    L = bb["out_layers"]
    thr_depth = max(v for k, v in d_thr.items() if "depth" in k)
    thr_feat = max(v for k, v in d_thr.items() if "feat" in k)
    rows = "\n".join(f"| {f} | {s:,} |" for f, s in sizes.items())
    keys_line = ""
    if keys_info is not None:
        keys_line = (f"\nThe full DA3METRIC-LARGE key list is `../da3_metric_large_keys.tsv` ({keys_info['entries']} "
                     f"state-dict entries, {keys_info['stored']} stored, {keys_info['params']:,} parameters, "
                     f"{len(keys_info['tied'])} tied). Its key set equals this case's, up to the number of blocks.\n")

    def sky_lines(name, st, shape):
        return (f"* `{name}` {tuple(shape)}: {st['sky_pixels']} of {st['pixels']} pixels are sky "
                f"({100 * st['sky_fraction']:.1f} %; per view {', '.join(f'{100 * v:.1f} %' for v in st['sky_fraction_per_view'])}). "
                f"Quantile (`sky_max_depth`) = {st['sky_max_depth']:.6g}. "
                f"`depth_head` range {st['depth_head_min']:.4g} .. {st['depth_head_max']:.4g} (median {st['depth_head_median']:.4g}); "
                f"`depth` range {st['depth_min']:.4g} .. {st['depth_max']:.4g}. "
                f"Closest sky value to the 0.3 threshold: {st['sky_margin_min_abs_sky_minus_0.3']:.2e} away.")

    return f"""# {CASE}: DA3 metric-depth (DA3METRIC-LARGE code path) tiny parity case

A **tiny random-weight DepthAnything3Net** built from the official Depth Anything 3 modules, on the same code
path as `da3metric-large.yaml` (DA3METRIC-LARGE), with small dimensions. File formats and key conventions are
those of the parity README (`../README.md`); every hyperparameter is in `config.json`, and `model.json` is the
architecture in the program's schema (`family: da3_mono`).

## Settings
* **Backbone** (`DinoV2` wrapper, keys `backbone.pretrained.*`, `DinoVisionTransformer`):
  * embed_dim {bb['embed_dim']}, depth {bb['depth']}, num_heads {bb['num_heads']} (head_dim {bb['embed_dim'] // bb['num_heads']}),
    mlp_ratio 4 (Mlp, erf GELU), patch 14, LayerScale on, no register tokens.
  * pos_embed grid {bb['pos_embed_grid']}x{bb['pos_embed_grid']} (img_size {14 * bb['pos_embed_grid']}, 1 + {bb['pos_embed_grid'] ** 2} tokens).
  * alt_start = qknorm_start = rope_start = -1: every block is per-frame self-attention over 1 + h*w tokens
    (cls + patches), no camera token, no RoPE, no q/k norm. cat_token False.
  * out_layers {L}. The head gets `final_norm(x)` of each out layer, patch tokens only (64 wide, not 128).
  * LayerNorm eps: block norms {bb['block_norm_eps']}, final norm {bb['final_norm_eps']} (q/k norm would be {bb['qk_norm_eps']}; absent here).
* **Head** (`DPT`): dim_in {bb['embed_dim']}, features {mj['head']['features']}, out_channels {mj['head']['out_channels']},
  1-channel `exp` depth branch (`scratch.output_conv2`) and ReLU sky branch (`scratch.sky_output_conv2`),
  `head.norm` is Identity (no weights), no pos-embed, down_ratio 1, no confidence output, no ray branch.
* **No** camera decoder / encoder / GS head (no `cam_dec.*` / `cam_enc.*` weights, no camera outputs).
* **Size:** {config['size']['params']:,} parameters, {config['size']['state_dict_entries']} state-dict entries, none tied.
{keys_line}
## How the outputs were produced
* Code: official DA3 repository, HEAD `{commit}`; modules `DinoV2` (official class and forward, with a tiny
  `DinoVisionTransformer` as its `pretrained`), `DPT`, `DepthAnything3Net`.
* Run: `DepthAnything3Net.forward(images)` with its defaults (no extrinsics), `model.eval()`, `torch.no_grad()`,
  fp32, CPU, 1 thread, torch {torch.__version__} ({config['run']['torch_package']}). torch 1.13 has no
  `F.scaled_dot_product_attention`, so the plain math version was substituted (no mask is used).
* `depth_head` and `sky` are from `model.head(feats, H, W, patch_start_idx=0)` on
  `feats = model.backbone(images, cam_token=None, export_feat_layers=[])`, i.e. what the forward computes before
  its sky step; `feat_<L>` are those `feats[k][0]` (B,S,h*w,64). The forward's own sky equals `sky` bitwise,
  and its depth equals `depth_head` on non-sky pixels.
* Sky step (`_process_mono_sky_estimation`): non_sky = `sky < 0.3`; if both counts exceed 10,
  q = `torch.quantile(depth[non_sky], 0.99)` (float32, linear interpolation) over **all views of the batch together**
  (a random subsample of 100000 is taken only above 100000 non-sky pixels; not reached here, so nothing is random),
  then `depth[~non_sky] = q`. `sky_max_depth` stores q. Note that torch.quantile computes the rank
  `0.99 * (n - 1)` in the input dtype (float32), e.g. 24934.140625 instead of 24934.14 for n = 25187, before the
  linear interpolation between the two neighbouring sorted values; a hand-written port that computes the rank in
  double differs by about 1e-6 here (well inside the tolerance, but not bitwise).
* Inputs: `images` {tuple(SHAPE_MAIN)} = 7x9 patches, so the 8x8 pos_embed is bicubic-interpolated with
  scale_factor ((7+0.1)/8, (9+0.1)/8) (align_corners False, no antialias). The scale factor, not the size ratio,
  maps output to input coordinates: src = (dst + 0.5) * 8/7.1 - 0.5 for rows (8/9.1 for columns), and the output
  size is floor(8 * 7.1/8) = 7 (resp. 9). The cls entry of pos_embed is added unchanged. `images_square` {tuple(SHAPE_SQUARE)} =
  8x8 patches with H == W, so pos_embed is used as is. Shifted crops of smooth random canvases in [0,1],
  ImageNet-normalized.
* Weights (seed {SEED_WEIGHTS}, one `randn` per parameter in `named_parameters()` order): >=2-D weights
  N(0, 1/fan_in) with fan_in = `weight[0].numel()` (also for ConvTranspose2d); 1-D biases N(0, 0.02^2);
  LayerNorm weight 1 + N(0, 0.1^2), bias N(0, 0.05^2); LayerScale gammas N(0.5, 0.1^2); cls_token and pos_embed
  N(0, 0.5^2). Then `head.scratch.output_conv2.2.bias` was shifted so that the median depth is about
  {TARGET_MEDIAN_DEPTH:g}, and `head.scratch.sky_output_conv2.2.bias` so that about 30 % of the pixels are sky, with the
  threshold put in the widest gap of the sorted sky logits (details in `config.json` → `init.calibrated_biases`).

## Sky statistics and depth ranges
{sky_lines('images', st_a, SHAPE_MAIN)}
{sky_lines('images_square', st_b, SHAPE_SQUARE)}

## Observed numbers
* Rerun in the same process: bitwise identical.
* 1 thread vs 2 threads: max |d| {thr_feat:.2g} on features, {thr_depth:.2g} on depth.
* fp32 vs fp64 (same weights): max |d| {d64['feat_*']:.2g} / {d64['square/feat_*']:.2g} on features,
  {d64['depth']:.2g} / {d64['square/depth']:.2g} on depth (relative {d64['depth_rel']:.2g} / {d64['square/depth_rel']:.2g}),
  {d64['sky']:.2g} / {d64['square/sky']:.2g} on sky (images / images_square). The sky mask is the same in fp64.
* Suggested check: the strict level of `../README.md` (atol = rtol = 2e-5) on every key. A sky-mask flip would
  show as an O(1) error on a pixel; the closest sky value is far from 0.3 (see above), so none is expected.

## Files
| file | size (bytes) |
|---|---|
{rows}
| README.md | this file |

`outputs.safetensors` keys: `depth`, `depth_head`, `sky`, `sky_max_depth` [1], {', '.join(f'`feat_{l}`' for l in L)},
then the same with the `square/` prefix. `inputs.safetensors`: `images`, `images_square`.

## Licence and regeneration
The official DA3 code is Apache-2.0 (ByteDance Ltd.; DINOv2 parts Meta). This directory holds only data produced
by running it; no official code is included. To regenerate (identical bytes), with torch, numpy, omegaconf and the
einops/addict stand-ins described in the script's docstring on PYTHONPATH:

```
python3 tools/parity/make_da3_metric_fixture.py --da3-src <DA3 checkout>/src \\
    --out tests/data/parity/{CASE} --keys-tsv tests/data/parity/da3_metric_large_keys.tsv
```
"""


if __name__ == "__main__":
    main()
