# rrr eval --benchmark scannet_pose_long: camera pose on ScanNet scans_test as the number of input
# frames grows (the R^3 paper's long-sequence pose figure; no public code defines the selection).
# For each length N: the first N frames of every scene at `stride` (consecutive frames by default),
# one pass each; Sim(3) ATE / RPE as scannet_pose. Scenes with fewer frames are left out at that
# length. Predictions: <predictions>/n<N>/<scene>/camera/NNNNNN.npz; results <out>/n<N>/ plus
# <out>/results.{json,md} with one row per length.
dataset: scannet_test
dataset_params: []            # first / stride / max_frames are set per length
sequences: []
prediction_source: camera
gt_timestamps_when_lengths_match: true
sample_sequences: 0
sample_seed: 0
table: relpose
metrics:
  align: sim3
  associate_by_timestamp: true
  max_time_difference: 0.01
lengths: [100, 200, 300, 400, 500, 600, 700, 800, 900, 1000]
stride: 1
skip_shorter: true
