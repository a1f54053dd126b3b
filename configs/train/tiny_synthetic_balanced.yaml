# The direction-balanced recipe for the tiny R^3 (docs/training.md, "Does the model read image
# motion?"): the bundled model's scenes and model, but half of the clips played backwards, so the
# synthetic cameras' one direction of travel tells nothing, two-view clips (8 per step) for the
# first 60 % of the run and 2-4 views after, and a longer, gentler schedule (3e-4 peak, cosine to
# 1e-5 over 12000 steps). 230,400 views: about 100 minutes of one core of the 2-core machine at
# its 38-39 views/s. One thread, so bit-reproducible like tiny_synthetic.yaml (a resumed run too).
# Its model is the first from-scratch one here whose rotation error is below the identity
# predictor's both forwards and backwards (0.90 / 0.90 on the two-view check, 0.83 / 0.81 on
# `rrr demo`'s sequence); that is far from the targets of a model worth shipping (0.5), so
# models/ keeps the tiny_synthetic.yaml model.
stage: 2
steps: 12000
seed: 0
device: cpu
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
  clips_per_batch: 8
  views_min: 2
  views_max: 2
  views_max_late: 4
  curriculum_switch: 0.6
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
    warmup_steps: 200
    total_steps: 12000
checkpoint:
  every: 1000
  keep_last: 20
log:
  every: 50
distributed:
  backend: auto
  bucket_mb: 25
