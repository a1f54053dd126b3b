# CUT3R's code protocol for sintel_depth (IRLS scale fit), for comparison with CUT3R-based tables:
# rrr eval --benchmark sintel_depth --config configs/eval/cut3r/sintel_depth.yaml. The default
# (configs/eval/sintel_depth.yaml) is the R^3 paper's median scale.
# rrr eval --benchmark sintel_depth: video depth on MPI Sintel (CUT3R eval/video_depth, run.sh).
# The 14 evaluation sequences, all frames; valid = 0 < gt < 70, aligned prediction clamped to 70.
# Predictions: <predictions>/<sequence>/depth/NNNNNN.npy, one per frame.
dataset: sintel
dataset_params: ["stride=1", "max_frames=0"]
sequences: []
depth:
  align: scale                # CUT3R run.sh: --align scale (per-sequence IRLS L1 scale)
  max_depth: 70
  clip_pred: 70
  adam_lr: 0.0001
  adam_max_iterations: 1000
  adam_tolerance: 1e-06
