# Stage D of the direction-balanced recipe (docs/training.md, "Stage D: one unit for depth and
# translation"): the stage-C model continued on stage C's data with two loss changes.
# * loss.scene_scale: first_frame. Translations are in units of the clip's first frame's median
#   depth, a frame every later frame attends to under frame-causal attention (stage C's unit, the
#   mean over all frames of the clip, depends on frames a causal prediction cannot see). In a stream
#   the first frame is the segment's anchor, kept in every context.
# * loss.depth_normalization: scene_scale. The depth target is divided by the same unit and the
#   prediction is not normalised, so the network's depth is in the unit of its translations, which
#   metric anchoring on depth (rrr reconstruct --metric-depth) needs.
#   rrr train --config configs/train/tiny_synthetic_scene_unit.yaml --out runs/scene_unit \
#     --set model.init_checkpoint=models/r3_tiny_synthetic.safetensors
# (the bundled stage-C model; the measured run started from it). 42 minutes of one core beside
# other work, 2.6 GB.
# Measured, not bundled: its pairs are slightly better than stage C's, its demo trajectories are not
# (docs/training.md, "Stage D"). One thread, bit-reproducible.
stage: 2
steps: 1500
seed: 0
device: cpu
threads: 1
model:
  config: configs/model/r3_tiny.yaml
  init_checkpoint: ""  # the stage-C model: --set model.init_checkpoint=FILE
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
    total_steps: 1500
checkpoint:
  every: 250
  keep_last: 20
log:
  every: 50
distributed:
  backend: auto
  bucket_mb: 25
