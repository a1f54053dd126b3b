rrr_add_test(test_stream
  SOURCES pose_aggregation_test.cpp keyframe_bank_test.cpp outlier_gate_test.cpp stream_backend_test.cpp
    official_policy_test.cpp stream_options_test.cpp segment_manager_test.cpp fallback_fusion_test.cpp
  DEPS rrr_stream nlohmann_json::nlohmann_json)
# The simulator's must-show numbers need the trajectory evaluator (eval sits above stream; tests may use it).
rrr_add_test(test_stream_simulator SOURCES stream_simulator_test.cpp DEPS rrr_stream rrr_eval rrr_io TIMEOUT 600)
if(RRR_BUILD_BENCHMARKS)
  # Back-end memory over a 10,000-frame simulated stream (tests/bench/; not registered with ctest).
  add_executable(stream_memory_bench ${PROJECT_SOURCE_DIR}/tests/bench/stream_memory_bench.cpp)
  target_link_libraries(stream_memory_bench PRIVATE rrr_stream nlohmann_json::nlohmann_json)
  target_include_directories(stream_memory_bench PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(stream_memory_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
