#!/usr/bin/env python3
"""scripts/bench_official.py: our driver that times the official Python R^3 code on the CPU.

Run it through scripts/bench_official.sh, which unpacks the official code (github.com/KevinXu02/R3,
fetched at run time, never stored here), Debian's PyTorch 1.13 and the stand-in modules, and
starts this with the working directory at the official code's root.

It builds the official `R3.models.r3.R3` wrapper around the official DepthAnything3Net:
  large: the official configs/r3-large.yaml as it is (DA3-Large ViT-L/14 backbone with
         frame-causal global blocks from 8, DualDPT 256 / [256, 512, 1024, 1024], CameraDecRel);
  small: the same file with a ViT-S/14 backbone, cross-frame blocks from 6 and the DA3-Small head
         (64 / [48, 96, 192, 384]), i.e. rrr's configs/model/r3_small.yaml (no official
         checkpoint has this shape);
with random weights (>= 2-D: N(0, 1/fan_in); 1-D: their defaults + N(0, 0.02^2); tokens
N(0, 0.5^2); pos_embed N(0, 0.02^2)), fp32, torch.no_grad, eval. The online presets are those
infer.py receives from demo.py: keyframe_mode novelty, threshold 0.985, max interval 30, max 100
keyframes, recent frames 0, bank_initial_frames 1, fallback off, metric scale off, greedy relative
pose reconstruction with infer.py's reconstruction defaults, use_ray_pose=False; the KV cache mode
is --kv-cache-mode (all = demo.py --mode test, dynamic = --mode local).

Torch 1.13 has no F.scaled_dot_product_attention: a math version is patched in. Flex attention is
forced off (the backbone's flex-attention parameter check returns None) so that a multi-frame
causal forward builds the dense frame-causal mask instead of running unmasked.

Timing: the wrapper's per-frame online step (`_run_online_step`, what the official online loop
calls once per frame) is wrapped with time.perf_counter. A warm-up stream of --warmup frames runs
first, then the online state is cleared and a stream of --frames frames is timed. Optionally a
--clip-frames frame-causal forward of the network on a whole clip (DepthAnything3Net.forward, as
infer.py --wrapper_mode offline calls it) is timed. One JSON line goes to stdout; everything the
official code prints goes to stderr.
"""

import argparse
import json
import math
import os
import resource
import statistics
import sys
import time


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--config", choices=["large", "small"], default="small")
    p.add_argument("--height", type=int, default=210)
    p.add_argument("--width", type=int, default=280)
    p.add_argument("--frames", type=int, default=8, help="timed online steps")
    p.add_argument("--warmup", type=int, default=2, help="online steps of the separate warm-up stream")
    p.add_argument("--clip-frames", type=int, default=0, help="frames of the timed causal clip forward (0: none)")
    p.add_argument("--kv-cache-mode", choices=["all", "dynamic"], default="all")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--heap", default="system", help="recorded only (the caller sets GLIBC_TUNABLES)")
    p.add_argument("--r3-commit", default="", help="recorded only")
    p.add_argument("--seed", type=int, default=1234)
    return p.parse_args()


def math_sdpa(query, key, value, attn_mask=None, dropout_p=0.0, is_causal=False, scale=None):
    """F.scaled_dot_product_attention for torch < 2: softmax((q * scale) k^T + mask) v."""
    import torch

    s = scale if scale is not None else query.shape[-1] ** -0.5
    attn = (query * s) @ key.transpose(-2, -1)
    if is_causal:
        L, S = query.shape[-2], key.shape[-2]
        keep = torch.ones(L, S, dtype=torch.bool, device=query.device).tril(diagonal=S - L)
        attn = attn.masked_fill(~keep, float("-inf"))
    if attn_mask is not None:
        if attn_mask.dtype == torch.bool:
            attn = attn.masked_fill(~attn_mask, float("-inf"))
        else:
            attn = attn + attn_mask
    attn = attn.softmax(dim=-1)
    if dropout_p > 0.0:
        attn = torch.nn.functional.dropout(attn, p=dropout_p)
    return attn @ value


def da3_config(name):
    from omegaconf import OmegaConf

    cfg = OmegaConf.to_container(OmegaConf.load("configs/r3-large.yaml"), resolve=True)
    if name == "small":
        cfg["net"].update(name="vits", out_layers=[5, 7, 9, 11], alt_start=6, qknorm_start=6, rope_start=6)
        cfg["head"].update(dim_in=768, features=64, out_channels=[48, 96, 192, 384])
        cfg["cam_dec"].update(dim_in=768)
    return cfg


def randomize(model, seed):
    import torch

    torch.manual_seed(seed)
    with torch.no_grad():
        for name, p in model.named_parameters():
            leaf = name.rsplit(".", 1)[-1]
            if "token" in leaf:
                p.normal_(0.0, 0.5)
            elif "pos_embed" in leaf:
                p.normal_(0.0, 0.02)
            elif p.dim() >= 2:
                fan_in = p.numel() / p.shape[0]
                p.normal_(0.0, 1.0 / math.sqrt(fan_in))
            else:
                p.add_(torch.randn_like(p) * 0.02)


def nonfinite_entries(obj, prefix="", out=None, depth=0):
    """Names of float tensors (recursively through dicts / lists) with NaN or inf."""
    import torch

    if out is None:
        out = []
    if depth > 6:
        return out
    if isinstance(obj, torch.Tensor):
        if obj.is_floating_point() and obj.numel() and not bool(torch.isfinite(obj).all()):
            out.append(prefix or "<tensor>")
    elif isinstance(obj, dict):
        for k, v in obj.items():
            nonfinite_entries(v, f"{prefix}.{k}" if prefix else str(k), out, depth + 1)
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            nonfinite_entries(v, f"{prefix}[{i}]", out, depth + 1)
    return out


def main():
    args = parse_args()
    json_out = sys.stdout
    sys.stdout = sys.stderr  # the official code prints its diagnostics; keep stdout for the JSON

    import torch
    import torch.nn.functional as F

    torch.set_num_threads(args.threads)
    sdpa_patched = not hasattr(F, "scaled_dot_product_attention")
    if sdpa_patched:
        F.scaled_dot_product_attention = math_sdpa

    import depth_anything_3.model.dinov2.layers.attention as official_attention
    import depth_anything_3.model.dinov2.vision_transformer as official_vit
    from R3.models.r3 import R3

    official_attention.FLEX_ATTENTION_AVAILABLE = False
    official_vit.DinoVisionTransformer._get_flex_attn_params = lambda self, *a, **k: None

    if args.height % 14 or args.width % 14:
        raise SystemExit("bench_official.py: height and width must be multiples of 14")

    t0 = time.perf_counter()
    model = R3(
        da3_cfg=da3_config(args.config),
        teacher_embed_dim=2048,
        student_embed_dim=2048,
        freeze="none",
        online_mode=True,
        online_kv_cache_mode=args.kv_cache_mode,
        online_kv_backend="dense",
        flashinfer_page_size=0,
        online_recent_frames=0,
        online_verbose=True,
        bank_initial_frames=1,
        keyframe_mode="novelty",
        keyframe_interval=10,
        keyframe_novelty_threshold=0.985,
        keyframe_max_interval=30,
        keyframe_max_keyframes=100,
        keyframe_pose_confidence_ratio=0.0,
        online_fallback_enabled=False,
        drought_length=3,
        drought_threshold=1.0,
        drought_threshold_pct=50.0,
        drought_threshold_warmup_frames=5,
        num_bridge_frames=5,
        evict_low_conf_threshold=0.0,
        evict_low_conf_threshold_pct=0.0,
        evict_low_conf_warmup_frames=3,
        fallback_ref_mode="bridge",
        min_segment_frames=0,
        max_segment_frames=0,
        fallback_replay_attention="full",
        depth_scale_mode="ransac",
        metric_scale_enabled=False,
        compute_sky_mask=False,
    )
    randomize(model, args.seed)
    model.eval()
    build_s = time.perf_counter() - t0
    n_params = sum(p.numel() for p in model.parameters())

    # What infer.py passes to the online forward (its argparse defaults, greedy reconstruction).
    forward_kwargs = dict(
        use_ray_pose=False,
        pose_max_recent=0,
        bootstrap_full_attention_frames=0,
        runtime_stats_every=0,
        runtime_stats_path="",
        rel_pose_reconstruction_method="greedy",
        rel_pose_reconstruction_kwargs={
            "topn_conf": 999, "score_mode": "auto", "pgo_num_iters": 100, "pgo_lr": 0.05,
            "pgo_weight_T": 1.0, "pgo_weight_R": 0.5, "pgo_weight_fl": 0.1, "pgo_init_prior_weight": 1e-4,
            "pgo_keyframe_stride": 0, "edge_percentile_cutoff": 0.0, "geman_mcclure_c": 0.0, "dcs_phi": 0.0,
            "max_translation_per_frame": 0.0,
        },
    )

    step_seconds = []
    nonfinite = []  # float outputs with NaN / inf
    problems = []  # other failed checks
    official_step = model._run_online_step

    def timed_step(*a, **k):
        s = time.perf_counter()
        out = official_step(*a, **k)
        step_seconds.append(time.perf_counter() - s)
        nonfinite.extend(f"step{len(step_seconds) - 1}:{n}" for n in nonfinite_entries(out))
        return out

    model._run_online_step = timed_step  # the instance attribute shadows the bound method

    gen = torch.Generator().manual_seed(args.seed + 1)

    def stream(n):
        # Frames in [-1, 1], the range infer.py's loader gives; the wrapper normalises them.
        images = torch.rand(1, n, 3, args.height, args.width, generator=gen) * 2 - 1
        del step_seconds[:]
        with torch.no_grad():
            model.clear_online_state()
            preds = model(images, **forward_kwargs)
        nonfinite.extend(f"stream:{n}" for n in nonfinite_entries(
            {k: preds.get(k) for k in ("depth", "depth_conf", "pose_enc")}))
        return list(step_seconds)

    warmup_steps = stream(args.warmup) if args.warmup > 0 else []
    steps = stream(args.frames)
    cached = len(getattr(model.online_state, "cache_frame_ids", []) or [])
    if args.kv_cache_mode == "all" and cached != args.frames:
        problems.append(f"stream: {cached} frames in the KV cache after {args.frames} steps")
    model.clear_online_state()

    clip = None
    if args.clip_frames > 0:
        images = torch.rand(1, args.clip_frames, 3, args.height, args.width, generator=gen) * 2 - 1
        images = (images + 1) / 2
        mean = torch.tensor([0.485, 0.456, 0.406]).view(1, 1, 3, 1, 1)
        std = torch.tensor([0.229, 0.224, 0.225]).view(1, 1, 3, 1, 1)
        images = (images - mean) / std
        with torch.no_grad():
            s = time.perf_counter()
            out = model.da3(images, export_feat_layers=[], use_ray_pose=False)
            clip_s = time.perf_counter() - s
        nonfinite.extend(f"clip:{n}" for n in nonfinite_entries(
            {k: out.get(k) for k in ("depth", "depth_conf", "rel_pose_enc", "extrinsics")}))
        # The backbone caches every dense mask it builds: none means the clip ran unmasked.
        masks = len(getattr(model.da3.backbone.pretrained, "_attn_mask_cache", {}))
        if masks == 0:
            problems.append("clip: no dense frame-causal mask was built (flex attention not forced off?)")
        clip = {"frames": args.clip_frames, "seconds": clip_s, "dense_causal_masks_built": masks}

    result = {
        "program": "official R3 (KevinXu02/R3)",
        "r3_commit": args.r3_commit,
        "config": args.config,
        "height": args.height,
        "width": args.width,
        "params": n_params,
        "kv_cache_mode": args.kv_cache_mode,
        "warmup_frames": args.warmup,
        "frames": args.frames,
        "median_s": statistics.median(steps) if steps else None,
        "mean_s": statistics.mean(steps) if steps else None,
        "median_s_frames_1_on": statistics.median(steps[1:]) if len(steps) > 1 else None,
        "steps_s": [round(x, 4) for x in steps],
        "warmup_steps_s": [round(x, 4) for x in warmup_steps],
        "clip": clip,
        "kv_cached_frames": cached,
        "finite": not nonfinite,
        "nonfinite": nonfinite[:20],
        "problems": problems,
        "build_s": round(build_s, 2),
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
        "openblas_num_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
        "heap": args.heap,
        "glibc_tunables": os.environ.get("GLIBC_TUNABLES"),
        "sdpa": "math patch" if sdpa_patched else "torch",
        "dtype": "float32",
        "peak_rss_gb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0 / 1024.0, 2),
    }
    json_out.write(json.dumps(result) + "\n")
    json_out.flush()
    return 0 if not (nonfinite or problems) else 3


if __name__ == "__main__":
    sys.exit(main())
