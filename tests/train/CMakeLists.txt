# Tests of the trainer's parts (train/).
rrr_add_test(train_losses_test SOURCES losses_test.cpp DEPS rrr_train_core TIMEOUT 120)
rrr_add_test(train_training_test SOURCES training_test.cpp DEPS rrr_train_core TIMEOUT 120)
target_precompile_headers(train_training_test PRIVATE <torch/torch.h>)
# Two training steps through the trainer's device, process group and optimiser, without the data
# layer (tests/bench/network_train_check.cpp; scripts/gpu_check.sh runs it on a GPU).
add_executable(network_train_check ${PROJECT_SOURCE_DIR}/tests/bench/network_train_check.cpp)
target_link_libraries(network_train_check PRIVATE rrr_train_core rrr_model CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(network_train_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_test(NAME NetworkTrainCheck.TwoStepsOnTheCpuWithAGlooGroupOfOneLowerTheLoss
         COMMAND network_train_check --device cpu --backend auto --precision fp32
                 --case ${PROJECT_SOURCE_DIR}/tests/data/parity/r3_tiny_a)
set_tests_properties(NetworkTrainCheck.TwoStepsOnTheCpuWithAGlooGroupOfOneLowerTheLoss PROPERTIES TIMEOUT 120
                     ENVIRONMENT "MASTER_PORT=29731")
if(NOT RRR_MODULES STREQUAL "all")
  return()
endif()
rrr_add_test(train_metrics_log_test SOURCES metrics_log_test.cpp DEPS rrr_train opencv_imgcodecs TIMEOUT 60)
rrr_add_test(train_options_test SOURCES train_options_test.cpp DEPS rrr_train TIMEOUT 60)
target_precompile_headers(train_options_test REUSE_FROM train_training_test)
rrr_add_test(train_export_test SOURCES export_test.cpp DEPS rrr_trainer TIMEOUT 120)
rrr_add_test(train_trainer_test SOURCES trainer_test.cpp DEPS rrr_trainer nlohmann_json::nlohmann_json opencv_imgcodecs TIMEOUT 300)
# Training-step time and memory (tests/bench/train_step_bench.cpp; not registered with ctest;
# results in docs/training.md).
add_executable(train_step_bench ${PROJECT_SOURCE_DIR}/tests/bench/train_step_bench.cpp)
target_link_libraries(train_step_bench PRIVATE rrr_trainer CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(train_step_bench PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(train_step_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
