# CUT3R's code protocol for kitti_depth (IRLS scale fit), for comparison with CUT3R-based tables:
# rrr eval --benchmark kitti_depth --config configs/eval/cut3r/kitti_depth.yaml. The default
# (configs/eval/kitti_depth.yaml) is the R^3 paper's median scale.
# rrr eval --benchmark kitti_depth: video depth on KITTI (CUT3R eval/video_depth): the gathered
# val_selection_cropped subset, first 110 frames per drive; valid = gt > 0 (no 80 m cap in CUT3R).
dataset: kitti_depth
dataset_params: ["stride=1", "max_frames=110"]
sequences: []
depth:
  align: scale                # CUT3R run.sh: --align scale (per-sequence IRLS L1 scale)
  max_depth: 0
  clip_pred: 0
  adam_lr: 0.0001
  adam_max_iterations: 1000
  adam_tolerance: 1e-06
