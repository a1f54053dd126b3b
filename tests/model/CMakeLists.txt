# GoogleTest suites of rrr_model; the parity fixtures are in tests/data/parity.
rrr_add_test(test_model_heads SOURCES heads_test.cpp compute_threads_test.cpp cpu_kernels_test.cpp
  DEPS rrr_model ${CMAKE_DL_LIBS} TIMEOUT 120)
rrr_add_test(test_model SOURCES network_parity_test.cpp streaming_test.cpp checkpoint_config_test.cpp
  mono_depth_test.cpp DEPS rrr_model TIMEOUT 300)
rrr_add_test(test_activation_checkpoint SOURCES activation_checkpoint_test.cpp DEPS rrr_model TIMEOUT 120)
if(RRR_BUILD_BENCHMARKS)
  # Network speed (tests/bench/network_bench.cpp; not registered with ctest; results in docs/model.md).
  add_executable(network_bench ${PROJECT_SOURCE_DIR}/tests/bench/network_bench.cpp)
  target_link_libraries(network_bench PRIVATE rrr_model CLI11::CLI11 nlohmann_json::nlohmann_json)
  set_target_properties(network_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
rrr_add_test(test_geometry_torch SOURCES tensor_bridge_test.cpp DEPS rrr_geometry_torch TIMEOUT 60)
if(RRR_MODULES STREQUAL "all")
  # These two run the rrr program.
  rrr_add_test(test_model_info SOURCES model_info_test.cpp DEPS rrr_model TIMEOUT 120)
  add_dependencies(test_model_info rrr)
  target_compile_definitions(test_model_info PRIVATE RRR_PROGRAM="$<TARGET_FILE:rrr>")
  rrr_add_test(test_model_forward_cli SOURCES forward_cli_test.cpp DEPS rrr_model TIMEOUT 300)
  add_dependencies(test_model_forward_cli rrr)
  target_compile_definitions(test_model_forward_cli PRIVATE RRR_PROGRAM="$<TARGET_FILE:rrr>")
endif()
