# rrr eval --benchmark bonn_depth: video depth on Bonn RGB-D Dynamic (CUT3R eval/video_depth):
# frames [30:140] (110) of balloon2, crowd2, crowd3, person_tracking2, synchronous (put those
# folders under --root); valid = 0 < gt < 70, no clamp.
dataset: bonn
dataset_params: ["first=30", "stride=1", "max_frames=110"]
sequences: []
depth:
  align: median               # R^3 paper: "per-sequence median scale alignment"; CUT3R: configs/eval/cut3r/
  max_depth: 70
  clip_pred: 0
  adam_lr: 0.0001
  adam_max_iterations: 1000
  adam_tolerance: 1e-06
