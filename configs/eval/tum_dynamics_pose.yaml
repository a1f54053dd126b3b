# rrr eval --benchmark tum_dynamics_pose: camera pose on TUM RGB-D dynamic sequences
# (CUT3R / MonST3R groundtruth_90: rgb frames associated with ground truth, [::3][:90]).
# Put the freiburg3 dynamic sequences under --root; every folder there is evaluated.
dataset: tum_rgbd
dataset_params: ["stride=3", "max_frames=90"]
sequences: []
prediction_source: camera
gt_timestamps_when_lengths_match: true
metrics:
  align: sim3
  associate_by_timestamp: true
  max_time_difference: 0.01
