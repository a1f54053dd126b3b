# Stage 1 of the paper (appendix "Training details"): adapt DA3-Large into a frame-causal
# absolute-pose checkpoint. AdamW, constant LR 1e-4, 15k iterations, 4-16 views per clip.
# Only the global attention blocks and the heads are trained (about 110M of 372M parameters).
# The paper trains on 15 datasets; this schema reads one dataset per run: set its root with
#   rrr train --config configs/train/stage1_large.yaml --out DIR --set data.dataset.root=/data/scannet
stage: 1
steps: 15000
seed: 0
device: cuda
model:
  config: configs/model/r3_large.yaml
  init_checkpoint: ""        # DA3-LARGE model.safetensors: --set model.init_checkpoint=FILE
  # global blocks + the absolute camera branch (shared MLP, fc_t, fc_qvec, fc_fov)
  trainable: ['^backbone\.pretrained\.blocks\.(9|11|13|15|17|19|21|23)\.', '^cam_dec\.(backbone|fc_t|fc_qvec|fc_fov)\.']
data:
  dataset:
    name: scannet
    root: ""                 # required: the dataset root folder
    split: train
  clips_per_batch: 1
  views_min: 4
  views_max: 16
  views_max_late: 16
  image_width: 518
  image_height: 392
loss:
  pairs: causal
  alpha: 0.2
  focal_weight: 1.0
  depth_weight: 1.0
optimizer:
  weight_decay: 0.05
  grad_clip_norm: 1.0
  accumulation_steps: 1
  schedule:
    kind: constant
    base_lr: 1.0e-4
    warmup_steps: 0
    total_steps: 15000
checkpoint:
  every: 1000
  keep_last: 3
log:
  every: 10
distributed:
  backend: gloo
  bucket_mb: 25
