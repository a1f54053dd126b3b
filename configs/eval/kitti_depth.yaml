# rrr eval --benchmark kitti_depth: video depth on KITTI (CUT3R eval/video_depth): the gathered
# val_selection_cropped subset, first 110 frames per drive; valid = gt > 0 (no 80 m cap in CUT3R).
dataset: kitti_depth
dataset_params: ["stride=1", "max_frames=110"]
sequences: []
depth:
  align: median               # R^3 paper: "per-sequence median scale alignment"; CUT3R: configs/eval/cut3r/
  max_depth: 0
  clip_pred: 0
  adam_lr: 0.0001
  adam_max_iterations: 1000
  adam_tolerance: 1e-06
