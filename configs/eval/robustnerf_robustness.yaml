# rrr eval --benchmark robustnerf_robustness: distractor robustness on RobustNeRF: N_c = 30 clean
# frames of a scene, N_n in {10, 30, 50} from the other scenes, 4-frame clean prefix (frame 0 + the
# gate's 3 calibration frames), 10 trials.
dataset: robustnerf
dataset_params: []
sequences: []
num_clean: 30
num_distractors: [10, 30, 50]
calibration_prefix: 4        # frame 0 + the outlier gate's N_cal = 3 calibration frames, all clean
trials: 10
base_seed: 0
