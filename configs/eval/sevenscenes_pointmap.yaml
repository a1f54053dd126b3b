# rrr eval --benchmark sevenscenes_pointmap: sparse-view point maps on Microsoft 7-Scenes
# (CUT3R eval/mv_recon launch.py: SevenScenes(split="test", kf_every=200), resolution 512x384).
# The TestSplit sequences of every scene, frames [::200]; median shift / scale, 224 centre crop,
# ICP, Acc / Comp / NC (docs/benchmarks.md). Predictions: <predictions>/<scene>/seq-XX/
# depth/NNNNNN.npy + camera/NNNNNN.npz (pose, intrinsics), one per keyframe.
# The R^3 paper's text says "strides 200 and 100"; CUT3R's code uses 200 / 500.
dataset: 7scenes
dataset_params: ["depth=proj"]
sequences: []
kf_every: 200
kf_cap_half_length: false
max_frames: 0
crop_size: 224
metrics:
  icp: true
  icp_threshold: 0.1          # registration_icp max correspondence distance
  icp_max_iterations: 30
  icp_relative_fitness: 1e-06
  icp_relative_rmse: 1e-06
  normal_knn: 30
