# rrr eval --benchmark tum_dynamics_pose_long: camera pose on the TUM RGB-D dynamic sequences as
# the number of input frames grows (the R^3 paper's long-sequence pose figure; no public code
# defines the selection). For each length N: the first N associated rgb frames of every sequence
# at `stride` (consecutive frames by default),
# one pass each; Sim(3) ATE / RPE as tum_dynamics_pose. Sequences with fewer frames are left out at that
# length. Predictions: <predictions>/n<N>/<sequence>/camera/NNNNNN.npz; results <out>/n<N>/ plus
# <out>/results.{json,md} with one row per length.
dataset: tum_rgbd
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
