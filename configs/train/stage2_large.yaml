# Stage 2 of the paper: train the relative-pose head on the stage-1 checkpoint. AdamW, cosine
# 1e-4 -> 1e-5 over 25k iterations, gradient accumulation 2, 4-16 views per clip extended to
# 4-32 in the second half. Causal (past -> current) pairs, confidence-weighted losses, alpha 0.2.
#   rrr train --config configs/train/stage2_large.yaml --out DIR --set data.data_root=/data \
#     --set model.init_checkpoint=STAGE1/final.safetensors \
#     --set loss.depth_teacher.checkpoint=DA3-LARGE/model.safetensors
stage: 2
steps: 25000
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
  # The paper's 15 training datasets (appendix, table "Training datasets"), each in the layout of
  # docs/datasets.md under data_root (--set data.data_root=/data). Depth: ground truth on the
  # synthetic ones, the frozen DA3 teacher (loss.depth_teacher) on the LiDAR / RGB-D and COLMAP ones.
  # The paper publishes no sampling weights; every dataset gets the same share of the clips here.
  data_root: ""
  mixture:
    - {name: ase, root: ase, split: train, weight: 1.0, depth_target: ground_truth, max_sequences: 2000}
    - {name: arkitscenes, root: arkitscenes, split: train, weight: 1.0, depth_target: teacher}
    - {name: co3dv2, root: co3dv2, split: train, weight: 1.0, depth_target: teacher}
    - {name: dl3dv, root: dl3dv, split: train, weight: 1.0, depth_target: teacher}
    - {name: hypersim, root: hypersim, split: train, weight: 1.0, depth_target: ground_truth}
    - {name: mapfree, root: mapfree, split: train, weight: 1.0, depth_target: teacher}
    - {name: mvs_synth, root: mvs_synth, split: train, weight: 1.0, depth_target: ground_truth}
    - {name: omniworld_game, root: omniworld_game, split: train, weight: 1.0, depth_target: ground_truth}
    - {name: scannet, root: scannet, split: train, weight: 1.0, depth_target: teacher}
    - {name: scannetpp, root: scannetpp, split: train, weight: 1.0, depth_target: teacher}
    - {name: spring, root: spring, split: train, weight: 1.0, depth_target: ground_truth}
    - {name: tartanair, root: tartanair, split: train, weight: 1.0, depth_target: ground_truth}
    - {name: dynamic_replica, root: dynamic_replica, split: train, weight: 1.0, depth_target: ground_truth}
    - {name: vkitti2, root: vkitti2, split: train, weight: 1.0, depth_target: ground_truth}
    - {name: wildrgbd, root: wildrgbd, split: train, weight: 1.0, depth_target: teacher}
  # The paper's dynamic batch: about 96 views per 48 GB GPU with the DA3 teacher on (appendix,
  # "Training details"); clips of the drawn view count are packed up to this per-rank budget.
  views_per_batch: 96
  views_min: 4
  views_max: 16
  views_max_late: 32
  curriculum_switch: 0.5
  # Datasets at their own shapes: each clip takes the nearest aspect-ratio bucket (width / height)
  # at long side 518 (rrr's bucket set; the paper states none). image_width x image_height is the
  # inference size written into the export.
  shape: buckets
  long_side: 518
  aspect_ratios: [0.5625, 0.75, 1.0, 1.333, 1.5, 1.778, 2.0, 3.3]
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
    base_lr: 1.0e-4
    final_lr: 1.0e-5
    warmup_steps: 0
    total_steps: 25000
checkpoint:
  every: 1000
  keep_last: 3
log:
  every: 10
distributed:
  backend: auto
  bucket_mb: 25
