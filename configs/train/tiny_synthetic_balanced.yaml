# The direction-balanced recipe for the tiny R^3 (docs/training.md, "Does the model read image
# motion?"): the bundled model's scenes and model, but half of the clips played backwards, so the
# synthetic cameras' one direction of travel tells nothing; two-view clips (8 per step, strides
# 1-3) and a longer schedule (1e-3 peak after 200 warmup steps, cosine to 1e-5 over 12000 steps).
# 192,000 views: about 85 minutes of one core of the 2-core machine at its 38 views/s. One thread,
# so bit-reproducible like tiny_synthetic.yaml. Its model is the first from-scratch one here that
# reads image motion both ways on two-view pairs: on held-out seeds 1000 / 2000 / 3000 its rotation
# is 0.50 / 0.60 / 0.48 of the identity predictor's forwards and 0.65 / 0.75 / 0.53 backwards, with
# translation directions of 32-41 deg. It has seen gaps of 1-3 frames only. On 8-view clips (gaps
# up to 14) it is at 0.87-0.95 of identity, and `rrr demo`'s stream loses to chaining, so models/
# keeps the tiny_synthetic.yaml model.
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
  views_max_late: 2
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
    base_lr: 1.0e-3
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
