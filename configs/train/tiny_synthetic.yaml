# A tiny CPU run on procedural synthetic scenes (data_loaders/synthetic_scene.h): small images,
# 4-6 views per clip, the small R^3 model, relative-pose stage. No dataset download needed.
stage: 2
steps: 300
seed: 0
device: cpu
model:
  config: configs/model/r3_small.yaml
  init_checkpoint: ""
  trainable: ['^backbone\.pretrained\.blocks\.', '^cam_dec\.']
data:
  dataset:
    name: synthetic
    split: train
    params: ["scenes=64", "frames=24", "width=112", "height=84"]
  clips_per_batch: 2
  views_min: 4
  views_max: 6
  views_max_late: 6
  image_width: 112
  image_height: 84
loss:
  pairs: causal
  alpha: 0.2
  focal_weight: 1.0
  depth_weight: 1.0
optimizer:
  weight_decay: 0.01
  grad_clip_norm: 1.0
  accumulation_steps: 1
  schedule:
    kind: cosine
    base_lr: 3.0e-4
    final_lr: 3.0e-5
    warmup_steps: 20
    total_steps: 300
checkpoint:
  every: 100
  keep_last: 2
log:
  every: 5
distributed:
  backend: gloo
  bucket_mb: 25
