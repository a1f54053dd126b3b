# rrr eval --benchmark scannet_pose: camera pose on ScanNet scans_test (CUT3R / MonST3R pose_90:
# frames [:270:3], 90 frames). --root holds scans_test/<scene>/ as SensReader exports it.
dataset: scannet_test
dataset_params: ["stride=3", "max_frames=90"]
sequences: []
prediction_source: camera
gt_timestamps_when_lengths_match: true
metrics:
  align: sim3
  associate_by_timestamp: true
  max_time_difference: 0.01
