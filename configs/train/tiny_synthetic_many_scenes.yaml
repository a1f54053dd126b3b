# Stage C of the direction-balanced recipe (docs/training.md, "Does the model read image motion?"):
# the model of configs/train/tiny_synthetic_multiview.yaml (stage B) continued on 512 synthetic
# scenes instead of 64, with stage B's clips (2-8 views, strides 1-3, half of them played
# backwards, 40 views per step), LR 2e-4 after 50 warmup steps, cosine to 1e-5 over 2000 steps.
# On 64 scenes the model had learnt its training rooms: rotation 0.10 of the identity predictor's
# on a training scene against 0.34 on held-out ones. Start it from stage B's weights:
#   rrr train --config configs/train/tiny_synthetic_balanced.yaml --out runs/balanced
#   rrr train --config configs/train/tiny_synthetic_multiview.yaml --out runs/multiview \
#     --set model.init_checkpoint=runs/balanced/final.safetensors
#   rrr train --config configs/train/tiny_synthetic_many_scenes.yaml --out runs/many_scenes \
#     --set model.init_checkpoint=runs/multiview/final.safetensors
# About 80,000 views, 36 minutes of one core of the 2-core machine (all three stages: 3.0-3.4 hours).
# One thread, so bit-reproducible. Scene seeds 0-511 stay clear of the held-out seeds (1000+).
stage: 2
steps: 2000
seed: 0
device: cpu
threads: 1
model:
  config: configs/model/r3_tiny.yaml
  init_checkpoint: ""  # stage B's final.safetensors: --set model.init_checkpoint=FILE
  trainable: ['^backbone\.', '^head\.', '^cam_dec\.']
data:
  dataset:
    name: synthetic
    split: train
    params: ["scenes=512", "frames=24", "width=112", "height=84"]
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
    base_lr: 2.0e-4
    final_lr: 1.0e-5
    warmup_steps: 50
    total_steps: 2000
checkpoint:
  every: 250
  keep_last: 20
log:
  every: 50
distributed:
  backend: auto
  bucket_mb: 25
