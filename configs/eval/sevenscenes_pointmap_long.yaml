# rrr eval --benchmark sevenscenes_pointmap_long: dense 7-Scenes point maps at sequence lengths
# 200 / 500 / 1000 (the R^3 paper's long-sequence reconstruction table; no public code defines the
# selection). For each length N: the first N frames of every TestSplit sequence at `stride`
# (consecutive by default), one pass; then the sevenscenes_pointmap protocol (median shift / scale,
# 224 centre crop, ICP, Acc / Comp / NC) on all N views. Sequences with fewer frames (stairs: 500)
# are left out at that length. Predictions: <predictions>/n<N>/<scene>/seq-XX/{depth,camera}/.
dataset: 7scenes
dataset_params: ["depth=proj"]
sequences: []
kf_every: 1                   # replaced by `stride`
kf_cap_half_length: false
max_frames: 0                 # replaced by each length
crop_size: 224
metrics:
  icp: true
  icp_threshold: 0.1
  icp_max_iterations: 30
  icp_relative_fitness: 1e-06
  icp_relative_rmse: 1e-06
  normal_knn: 30
lengths: [200, 500, 1000]
stride: 1
skip_shorter: true
