rrr_add_test(test_eval SOURCES trajectory_metrics_test.cpp DEPS rrr_eval rrr_io)
rrr_add_test(test_eval_metrics SOURCES depth_metrics_test.cpp pointmap_metrics_test.cpp
  robustness_metrics_test.cpp depth_adam_torch_test.cpp pair_metrics_test.cpp
  DEPS rrr_eval rrr_io nlohmann_json::nlohmann_json Open3D::Open3D ${TORCH_LIBRARIES})
rrr_add_test(test_eval_benchmarks SOURCES benchmark_pose_test.cpp benchmark_depth_test.cpp benchmark_robustness_test.cpp DEPS rrr_eval_benchmarks rrr_eval rrr_data rrr_io nlohmann_json::nlohmann_json)
