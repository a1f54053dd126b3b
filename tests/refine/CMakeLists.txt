rrr_add_test(test_refine SOURCES pose_graph_test.cpp recorded_optima_test.cpp
  DEPS rrr_refine Ceres::ceres nlohmann_json::nlohmann_json)
if(RRR_BUILD_BENCHMARKS)
  # Refinement time on the generated graphs against the recorded optima (tests/bench/; not registered with ctest).
  add_executable(refine_bench ${PROJECT_SOURCE_DIR}/tests/bench/refine_bench.cpp)
  target_link_libraries(refine_bench PRIVATE rrr_refine nlohmann_json::nlohmann_json)
  target_include_directories(refine_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(refine_bench PRIVATE RRR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  set_target_properties(refine_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
