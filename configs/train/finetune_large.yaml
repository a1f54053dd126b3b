# Fine-tuning the official R^3 checkpoint on one's own data: stage 2 of the paper (the relative
# head, the focal head and the global blocks trained; configs/train/stage2_large.yaml) started from
# r3.safetensors, on one dataset in the frame-folder layout (docs/datasets.md: color/, depth/,
# camera/ per scene folder), at its own aspect ratio. Depth from the frozen DA3 teacher.
#   rrr train --config configs/train/finetune_large.yaml --out DIR \
#     --set data.dataset.root=/data/my_scenes --set model.init_checkpoint=r3.safetensors \
#     --set loss.depth_teacher.checkpoint=DA3-LARGE/model.safetensors
stage: 2
steps: 2000
seed: 0
device: cuda
# The paper fits long clips with bf16 mixed precision and gradient checkpointing.
precision: bf16
gradient_checkpointing: true
model:
  config: configs/model/r3_large.yaml
  init_checkpoint: ""
  # global blocks + the relative head (rel_backbone, fc_rel_*) + the focal head fc_fov: about 113.4M
  trainable: ['^backbone\.pretrained\.blocks\.(9|11|13|15|17|19|21|23)\.', '^cam_dec\.(rel_backbone|fc_rel_|fc_fov\.)']
data:
  dataset: {name: frame_folder, root: "", split: train}
  depth_target: teacher
  views_per_batch: 96
  views_min: 4
  views_max: 16
  views_max_late: 32
  curriculum_switch: 0.5
  # Each clip at its own aspect ratio (on the 14-pixel grid) at long side 518; image_width x
  # image_height is the inference size written into the export.
  shape: native
  long_side: 518
  image_width: 518
  image_height: 392
loss:
  pairs: causal
  alpha: 0.2
  focal_weight: 1.0
  depth_weight: 1.0
  depth_teacher:
    checkpoint: ""           # DA3-LARGE model.safetensors: --set loss.depth_teacher.checkpoint=FILE
    model_config: configs/model/da3_large.yaml
    mask_quantile: 0.3
optimizer:
  weight_decay: 0.05
  grad_clip_norm: 1.0
  accumulation_steps: 2
  schedule:
    kind: cosine
    base_lr: 1.0e-5
    final_lr: 1.0e-6
    warmup_steps: 0
    total_steps: 2000
checkpoint:
  every: 500
  keep_last: 3
log:
  every: 10
distributed:
  backend: auto
  bucket_mb: 25
