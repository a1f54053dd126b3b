# CUT3R's code protocol for bonn_depth (IRLS scale fit), for comparison with CUT3R-based tables:
# rrr eval --benchmark bonn_depth --config configs/eval/cut3r/bonn_depth.yaml. The default
# (configs/eval/bonn_depth.yaml) is the R^3 paper's median scale.
# rrr eval --benchmark bonn_depth: video depth on Bonn RGB-D Dynamic (CUT3R eval/video_depth):
# frames [30:140] (110) of balloon2, crowd2, crowd3, person_tracking2, synchronous (put those
# folders under --root); valid = 0 < gt < 70, no clamp.
dataset: bonn
dataset_params: ["first=30", "stride=1", "max_frames=110"]
sequences: []
depth:
  align: scale                # CUT3R run.sh: --align scale (per-sequence IRLS L1 scale)
  max_depth: 70
  clip_pred: 0
  adam_lr: 0.0001
  adam_max_iterations: 1000
  adam_tolerance: 1e-06
