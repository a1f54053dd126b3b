# rrr eval --benchmark sintel_pose: camera pose on MPI Sintel (CUT3R / MonST3R eval/relpose).
# The 14 evaluation sequences (alley_2 ... temple_3, the reader's default set), all frames.
# Predictions: <predictions>/<sequence>/camera/NNNNNN.npz. CUT3R runs the model at size 512.
dataset: sintel
dataset_params: ["stride=1", "max_frames=0"]
sequences: []
prediction_source: camera
gt_timestamps_when_lengths_match: true
metrics:
  align: sim3                 # evo ape/rpe with align=True, correct_scale=True
  associate_by_timestamp: true
  max_time_difference: 0.01
