# CUT3R's code protocol for nrgbd_pointmap (keyframe stride 500), for comparison with CUT3R-based tables:
# rrr eval --benchmark nrgbd_pointmap --config configs/eval/cut3r/nrgbd_pointmap.yaml. The default
# (configs/eval/nrgbd_pointmap.yaml) is the R^3 paper's stride 100.
# rrr eval --benchmark nrgbd_pointmap: sparse-view point maps on Neural RGB-D (CUT3R eval/mv_recon
# launch.py: NRGBD(split="test"), frames [::min(kf_every, N // 2)], resolution 512x384);
# median shift / scale, 224 centre crop, ICP, Acc / Comp / NC (docs/benchmarks.md).
# Predictions: <predictions>/<scene>/depth/NNNNNN.npy + camera/NNNNNN.npz, one per keyframe.
# Stride 100 as the R^3 paper's text states; CUT3R's code uses 500 (configs/eval/cut3r/nrgbd_pointmap.yaml).
dataset: nrgbd
dataset_params: []
sequences: []
kf_every: 500                 # CUT3R launch.py: NRGBD(kf_every=500)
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
