# rrr eval --benchmark dl3dv_pose: long-sequence camera pose on DL3DV-Benchmark (the R^3 paper's
# table "Long-sequence camera trajectory accuracy on DL3DV-Benchmark"; no public code defines it).
# Every frame of a seeded random subset of 25 of the listed scenes (304-439 frames each in the
# paper; its own subset is not published: pick yours with sample_seed or list them in
# `sequences`), one pass. Sim(3) ATE, ATE-norm = 100 ATE / GT path length (%), rotation RMSE after
# alignment (deg); means over scenes. Predictions: <predictions>/<scene>/camera/NNNNNN.npz.
dataset: dl3dv_benchmark
dataset_params: []
sequences: []
prediction_source: camera
gt_timestamps_when_lengths_match: true
sample_sequences: 25          # scenes drawn from the listed ones (0 = all)
sample_seed: 0
table: dl3dv
metrics:
  align: sim3
  associate_by_timestamp: true
  max_time_difference: 0.01
