rrr_add_test(test_eval SOURCES trajectory_metrics_test.cpp DEPS rrr_eval rrr_io)
rrr_add_test(test_eval_metrics SOURCES depth_metrics_test.cpp pointmap_metrics_test.cpp
  robustness_metrics_test.cpp depth_adam_torch_test.cpp pair_metrics_test.cpp
  DEPS rrr_eval rrr_io nlohmann_json::nlohmann_json Open3D::Open3D ${TORCH_LIBRARIES})
rrr_add_test(test_eval_benchmarks SOURCES benchmark_pose_test.cpp benchmark_depth_test.cpp benchmark_robustness_test.cpp benchmark_pointmap_test.cpp benchmark_long_sequence_test.cpp DEPS rrr_eval_benchmarks rrr_eval rrr_stream rrr_data rrr_io nlohmann_json::nlohmann_json)
# --checkpoint runs: the tiny parity checkpoint reconstructs fixture datasets through `rrr eval` (in-process).
rrr_add_test(test_eval_checkpoint SOURCES benchmark_checkpoint_test.cpp benchmark_protocol_test.cpp
  benchmark_registry_test.cpp
  DEPS rrr_cli rrr_eval_reconstruct rrr_eval_benchmarks rrr_eval rrr_data rrr_io nlohmann_json::nlohmann_json CLI11::CLI11)
rrr_add_test(test_eval_pairs SOURCES pair_evaluation_test.cpp DEPS rrr_eval_pairs rrr_data TIMEOUT 300)
