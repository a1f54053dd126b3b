# Stage B of the direction-balanced recipe (docs/training.md, "Does the model read image motion?"):
# the model of configs/train/tiny_synthetic_balanced.yaml (two-view clips) continued on clips of
# 2-8 views (strides 1-3, half of them played backwards), 40 views per step, LR 3e-4 after 100
# warmup steps, cosine to 1e-5 over 3600 steps. Start it from stage A's weights:
#   rrr train --config configs/train/tiny_synthetic_balanced.yaml --out runs/balanced
#   rrr train --config configs/train/tiny_synthetic_multiview.yaml --out runs/multiview \
#     --set model.init_checkpoint=runs/balanced/final.safetensors
# About 130,000 views, 60 minutes of one core of the 2-core machine (with stage A: 2.5-2.8 hours).
# One thread, so bit-reproducible. On the issue's 8-view protocol (held-out seeds 1000 / 2000 /
# 3000) its rotation is 0.38 / 0.52 / 0.35 of the identity predictor's forwards and 0.46 / 0.46 /
# 0.36 backwards, translation directions 21-38 deg; stage A alone was at 0.87-0.95.
stage: 2
steps: 3600
seed: 0
device: cpu
threads: 1
model:
  config: configs/model/r3_tiny.yaml
  init_checkpoint: ""  # stage A's final.safetensors: --set model.init_checkpoint=FILE
  trainable: ['^backbone\.', '^head\.', '^cam_dec\.']
data:
  dataset:
    name: synthetic
    split: train
    params: ["scenes=64", "frames=24", "width=112", "height=84"]
  clips_per_batch: 8
  views_per_batch: 40
  views_min: 2
  views_max: 8
  views_max_late: 8
  strides: [1, 2, 3]
  reverse_probability: 0.5
  image_width: 112
  image_height: 84
  cache_views: true
loss:
  pairs: causal
  alpha: 0.2
  focal_weight: 1.0
  depth_weight: 0.5
  absolute_pose_weight: 1.0
optimizer:
  weight_decay: 0.01
  grad_clip_norm: 1.0
  accumulation_steps: 1
  schedule:
    kind: cosine
    base_lr: 3.0e-4
    final_lr: 1.0e-5
    warmup_steps: 100
    total_steps: 3600
checkpoint:
  every: 250
  keep_last: 20
log:
  every: 50
distributed:
  backend: auto
  bucket_mb: 25
