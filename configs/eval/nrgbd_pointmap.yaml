# rrr eval --benchmark nrgbd_pointmap: sparse-view point maps on Neural RGB-D (CUT3R eval/mv_recon
# launch.py: NRGBD(split="test", kf_every=500), frames [::min(500, N // 2)], resolution 512x384);
# median shift / scale, 224 centre crop, ICP, Acc / Comp / NC (docs/benchmarks.md).
# Predictions: <predictions>/<scene>/depth/NNNNNN.npy + camera/NNNNNN.npz, one per keyframe.
# The R^3 paper's text says stride 100 for NRGBD (--set kf_every=100); CUT3R's code uses 500.
dataset: nrgbd
dataset_params: []
sequences: []
kf_every: 500
kf_cap_half_length: true
max_frames: 0
crop_size: 224
metrics:
  icp: true
  icp_threshold: 0.1
  icp_max_iterations: 30
  icp_relative_fitness: 1e-06
  icp_relative_rmse: 1e-06
  normal_knn: 30
