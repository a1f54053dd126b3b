# A tiny CPU run from scratch on procedural synthetic scenes (data_loaders/synthetic_scene.h): the
# tiny R^3 (configs/model/r3_tiny.yaml, every parameter trained), 112x84 images, 4-8 views per
# clip, the relative-pose stage with depth. No dataset download needed; about 10 minutes on 2 CPU
# cores. `rrr eval-pairs --checkpoint OUT/final.safetensors --synthetic-seed 1000` checks it on
# held-out scenes (training uses seeds 0..63). The model bundled until 2026-12-24 came from this
# file at commit 7682284, whose batch planner gave mostly 4-view clips (models/README.md); today's
# comes from tiny_synthetic_balanced.yaml, tiny_synthetic_multiview.yaml, tiny_synthetic_many_scenes.yaml.
stage: 2
steps: 850
seed: 0
device: cpu
# One intra-op thread (and one OpenBLAS thread): for a model this small a second thread gains little
# (train_step_bench on 2 cores: 0.269 vs 0.267 s per step), and one thread makes the run
# bit-reproducible (two runs wrote byte-identical final.safetensors files).
threads: 1
model:
  config: configs/model/r3_tiny.yaml
  init_checkpoint: ""
  trainable: ['^backbone\.', '^head\.', '^cam_dec\.']
data:
  dataset:
    name: synthetic
    split: train
    params: ["scenes=64", "frames=24", "width=112", "height=84"]
  clips_per_batch: 4
  views_min: 4
  views_max: 8
  views_max_late: 8
  image_width: 112
  image_height: 84
  cache_views: true
loss:
  pairs: causal
  alpha: 0.2
  focal_weight: 1.0
  depth_weight: 0.5
  # No stage 1 from DA3 weights here, so the stage-1 absolute-pose loss runs alongside the pairs
  # (docs/training.md): rotation 11.7 vs 15.0 deg on held-out seed 1000 without it.
  absolute_pose_weight: 1.0
optimizer:
  weight_decay: 0.01
  grad_clip_norm: 1.0
  accumulation_steps: 1
  schedule:
    kind: cosine
    base_lr: 1.0e-3
    final_lr: 5.0e-5
    warmup_steps: 50
    total_steps: 850
checkpoint:
  every: 200
  keep_last: 2
log:
  every: 10
distributed:
  backend: auto
  bucket_mb: 25
