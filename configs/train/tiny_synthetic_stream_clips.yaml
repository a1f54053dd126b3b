# Stage E of the direction-balanced recipe (docs/training.md, "Stage E: clips shaped like the
# stream's context"): the stage-D model continued with stage D's losses on clips that, half of the
# time, start with a frame 1-48 frames before the rest (data.far_anchor_probability / _max_gap), as
# a stream's context starts with its segment's anchor however far back it lies. The scenes render
# 60 frames (the demo's length) instead of 24, so such anchors exist.
#   rrr train --config configs/train/tiny_synthetic_stream_clips.yaml --out runs/stream_clips \
#     --set model.init_checkpoint=runs/scene_unit/final.safetensors
# 25 minutes of one core beside other work, 4.6 GB. Measured, not bundled (docs/training.md,
# "Stage E"). One thread, bit-reproducible.
stage: 2
steps: 1000
seed: 0
device: cpu
threads: 1
model:
  config: configs/model/r3_tiny.yaml
  init_checkpoint: ""  # the stage-D model: --set model.init_checkpoint=FILE
  trainable: ['^backbone\.', '^head\.', '^cam_dec\.']
data:
  dataset:
    name: synthetic
    split: train
    params: ["scenes=512", "frames=60", "width=112", "height=84"]
  clips_per_batch: 8
  views_per_batch: 40
  views_min: 2
  views_max: 8
  views_max_late: 8
  strides: [1, 2, 3]
  reverse_probability: 0.5
  far_anchor_probability: 0.5
  far_anchor_max_gap: 48
  image_width: 112
  image_height: 84
  cache_views: true
loss:
  pairs: causal
  alpha: 0.2
  focal_weight: 1.0
  depth_weight: 0.5
  absolute_pose_weight: 1.0
  scene_scale: first_frame
  depth_normalization: scene_scale
optimizer:
  weight_decay: 0.01
  grad_clip_norm: 1.0
  accumulation_steps: 1
  schedule:
    kind: cosine
    base_lr: 1.0e-4
    final_lr: 1.0e-5
    warmup_steps: 50
    total_steps: 1000
checkpoint:
  every: 250
  keep_last: 20
log:
  every: 50
distributed:
  backend: auto
  bucket_mb: 25
