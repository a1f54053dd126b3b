# The reconstructor's suites (rrr/reconstruct): frame sources, parity with the official runs, outputs,
# the CLI, soak, resume and metric scale.
rrr_add_test(test_reconstruct
  SOURCES reconstruct_source_test.cpp reconstruct_parity_test.cpp reconstruct_outputs_test.cpp
    reconstruct_cli_test.cpp reconstruct_soak_test.cpp reconstruct_resume_test.cpp reconstruct_metric_test.cpp
  DEPS rrr_cli rrr_reconstruct rrr_data rrr_io opencv_core opencv_imgcodecs opencv_videoio Open3D::Open3D
    nlohmann_json::nlohmann_json CLI11::CLI11 opencv_imgproc)
if(RRR_BUILD_BENCHMARKS)
  # Bounded-memory benchmark of the reconstructor (tests/bench/; not registered with ctest).
  add_executable(reconstruct_memory_bench ${PROJECT_SOURCE_DIR}/tests/bench/reconstruct_memory_bench.cpp)
  target_link_libraries(reconstruct_memory_bench PRIVATE rrr_reconstruct nlohmann_json::nlohmann_json)
  target_compile_definitions(reconstruct_memory_bench PRIVATE RRR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  set_target_properties(reconstruct_memory_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  # 10,000-frame soak of the reconstructor with every output on, CSV + SVG (docs/reliability.md).
  add_executable(reconstruct_soak_bench ${PROJECT_SOURCE_DIR}/tests/bench/reconstruct_soak_bench.cpp)
  target_link_libraries(reconstruct_soak_bench PRIVATE rrr_reconstruct rrr_eval nlohmann_json::nlohmann_json)
  target_compile_definitions(reconstruct_soak_bench PRIVATE RRR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  set_target_properties(reconstruct_soak_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
