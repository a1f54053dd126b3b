rrr_add_test(test_refine SOURCES pose_graph_test.cpp DEPS rrr_refine)
# The Ceres cross-check links Ceres privately; the library itself never does.
rrr_add_test(test_refine_ceres SOURCES ceres_cross_check_test.cpp DEPS rrr_refine Ceres::ceres)
if(RRR_BUILD_BENCHMARKS)
  # Time ratio of our L-BFGS against Ceres on the same graphs (tests/bench/; not registered with ctest).
  add_executable(refine_ceres_bench ${PROJECT_SOURCE_DIR}/tests/bench/refine_ceres_bench.cpp)
  target_link_libraries(refine_ceres_bench PRIVATE rrr_refine Ceres::ceres nlohmann_json::nlohmann_json)
  target_include_directories(refine_ceres_bench PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(refine_ceres_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
