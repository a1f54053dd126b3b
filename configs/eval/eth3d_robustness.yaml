# rrr eval --benchmark eth3d_robustness: distractor robustness on ETH3D (R^3 appendix "Robustness
# Details"): N_c = 14 clean frames of a scene, N_n in {5, 14, 30} distractors drawn from the other
# scenes, the first 4 frames clean (frame 0, which has no reference, and the 3 frames the gate
# calibrates on), 10 seeded trials (seed = base_seed + trial).
dataset: eth3d
dataset_params: []
sequences: []
num_clean: 14
num_distractors: [5, 14, 30]
calibration_prefix: 4        # frame 0 + the outlier gate's N_cal = 3 calibration frames, all clean
trials: 10
base_seed: 0
