# Stage F of the direction-balanced recipe, the bundled model's last stage (models/README.md;
# docs/training.md, "Stage F: the stream's clips at 168x126"): stage E's clips and losses at
# 168x126 (12x9 patches; the scenes rendered at that size), with strides 1-5, up to 9 views (the
# short-context stream's 8 context frames and the new one) and far anchors up to 59 frames back
# (the demo's 60 frames). Run three times in a row, each from the last one's weights, with data
# seeds 0, 1 and 3 (the third for 1200 steps):
#   rrr train --config configs/train/tiny_synthetic_stream_clips_168.yaml --out runs/F1 \
#     --set model.init_checkpoint=runs/E4/final.safetensors
#   rrr train --config configs/train/tiny_synthetic_stream_clips_168.yaml --out runs/F2 \
#     --set model.init_checkpoint=runs/F1/final.safetensors --set seed=1
#   rrr train --config configs/train/tiny_synthetic_stream_clips_168.yaml --out runs/F3 \
#     --set model.init_checkpoint=runs/F2/final.safetensors --set seed=3 \
#     --set steps=1200 --set optimizer.schedule.total_steps=1200
# 27, 27 and 53 minutes of one core beside other work; 7.5, 7.5 and 10.2 GB peak RSS (the cache of
# rendered 168x126 views grows with the steps). One thread, bit-reproducible.
stage: 2
steps: 600
seed: 0
device: cpu
threads: 1
model:
  config: configs/model/r3_tiny.yaml
  init_checkpoint: ""  # the previous model: --set model.init_checkpoint=FILE
  trainable: ['^backbone\.', '^head\.', '^cam_dec\.']
data:
  dataset:
    name: synthetic
    split: train
    params: ["scenes=512", "frames=60", "width=168", "height=126"]
  clips_per_batch: 8
  views_per_batch: 40
  views_min: 2
  views_max: 9
  views_max_late: 9
  strides: [1, 2, 3, 4, 5]
  reverse_probability: 0.5
  far_anchor_probability: 0.5
  far_anchor_max_gap: 59
  image_width: 168
  image_height: 126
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
    base_lr: 5.0e-5
    final_lr: 1.0e-5
    warmup_steps: 30
    total_steps: 600
checkpoint:
  every: 250
  keep_last: 20
log:
  every: 50
distributed:
  backend: auto
  bucket_mb: 25
