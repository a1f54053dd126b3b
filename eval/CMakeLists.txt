# rrr_eval: metrics and benchmark runners. Sits above every other library target.
rrr_add_library(rrr_eval
  SOURCES trajectory_metrics.cpp
    depth_metrics.cpp
    pointmap_metrics.cpp
    robustness_metrics.cpp
    pair_metrics.cpp
    confidence_bins.cpp
    svg_plot.cpp
  DEPS rrr_io
  PRIVATE_DEPS nlohmann_json::nlohmann_json
    opencv_imgproc opencv_core
    Open3D::Open3D)
# Bit-exact reproduction of numpy's float64 arithmetic (CUT3R's IRLS is chaotic): no FMA contraction.
set_source_files_properties(depth_metrics.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# Benchmark runners (rrr eval --benchmark): metrics over dataset readers and per-frame predictions.
rrr_add_library(rrr_eval_benchmarks SOURCES benchmark_common.cpp benchmark_pose.cpp benchmark_depth.cpp benchmark_robustness.cpp benchmark_pointmap.cpp benchmark_long_sequence.cpp DEPS rrr_eval PRIVATE_DEPS rrr_data rrr_io nlohmann_json::nlohmann_json opencv_imgproc)
# --checkpoint runs of the benchmark runners (dataset sequences streamed through the reconstructor),
# the benchmark registry (eval/benchmark_registry.h), `rrr eval` as a library call and the paper tables
# (links LibTorch through rrr_reconstruct; kept apart so the metric-only targets stay torch-free).
rrr_add_library(rrr_eval_reconstruct SOURCES sequence_frame_source.cpp benchmark_reconstruct.cpp benchmark_registry.cpp benchmark_run.cpp paper_tables.cpp benchmark_sweep.cpp
  DEPS rrr_eval_benchmarks rrr_reconstruct rrr_data PRIVATE_DEPS nlohmann_json::nlohmann_json)
# Pairwise relative-pose accuracy of a checkpoint (rrr eval-pairs): the network over clips of the
# data layer, preprocessed as in training.
rrr_add_library(rrr_eval_pairs SOURCES pair_evaluation.cpp DEPS rrr_eval rrr_reconstruct rrr_train rrr_model rrr_data PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_precompile_headers(rrr_eval_pairs PRIVATE <torch/torch.h>)
# rrr demo: a synthetic sequence reconstructed by a checkpoint, scored with identity / chaining
# baselines (the README's main job).
rrr_add_library(rrr_eval_demo SOURCES synthetic_demo.cpp DEPS rrr_eval rrr_eval_pairs rrr_reconstruct rrr_export rrr_stream rrr_train rrr_model rrr_data rrr_io)
target_precompile_headers(rrr_eval_demo PRIVATE <torch/torch.h>)
