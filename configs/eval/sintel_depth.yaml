# rrr eval --benchmark sintel_depth: video depth on MPI Sintel (CUT3R eval/video_depth, run.sh).
# The 14 evaluation sequences, all frames; valid = 0 < gt < 70, aligned prediction clamped to 70.
# Predictions: <predictions>/<sequence>/depth/NNNNNN.npy, one per frame.
dataset: sintel
dataset_params: ["stride=1", "max_frames=0"]
sequences: []
depth:
  align: median               # R^3 paper: "per-sequence median scale alignment"; CUT3R: configs/eval/cut3r/
  max_depth: 70
  clip_pred: 70
  adam_lr: 0.0001
  adam_max_iterations: 1000
  adam_tolerance: 1e-06
