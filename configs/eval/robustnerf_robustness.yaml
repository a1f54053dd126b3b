# rrr eval --benchmark robustnerf_robustness: distractor robustness on RobustNeRF: N_c = 30 clean
# frames of a scene, N_n in {10, 30, 50} from the other scenes, 3-frame clean prefix, 10 trials.
dataset: robustnerf
dataset_params: []
sequences: []
num_clean: 30
num_distractors: [10, 30, 50]
calibration_prefix: 3
trials: 10
base_seed: 0
