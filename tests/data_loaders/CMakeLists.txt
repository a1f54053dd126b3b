# Tests of the data layer (data_loaders/): conversions, representation, synthetic scenes, readers.
rrr_add_test(test_data_conversions SOURCES conversions_test.cpp DEPS rrr_data)
rrr_add_test(test_data_representation SOURCES representation_test.cpp DEPS rrr_data)
rrr_add_test(test_training_readers SOURCES training_readers_test.cpp DEPS rrr_data)
rrr_add_test(test_synthetic_scene SOURCES synthetic_scene_test.cpp DEPS rrr_data)
rrr_add_test(test_eval_readers SOURCES eval_readers_test.cpp DEPS rrr_data)
rrr_add_test(test_data_check SOURCES data_check_test.cpp DEPS rrr_data)
rrr_add_test(test_clip_sampling SOURCES clip_sampling_test.cpp DEPS rrr_data)
if(RRR_BUILD_BENCHMARKS)
  # Clips per second of the data layer (tests/bench/loader_bench.cpp; not registered with ctest;
  # results in docs/datasets.md).
  add_executable(loader_bench ${PROJECT_SOURCE_DIR}/tests/bench/loader_bench.cpp)
  target_link_libraries(loader_bench PRIVATE rrr_data CLI11::CLI11)
  set_target_properties(loader_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
