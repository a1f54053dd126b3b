# libFuzzer targets (clang only, -DRRR_BUILD_FUZZERS=ON). The parser under test is compiled into
# the fuzzer with the sanitizer flags so that its coverage guides the fuzzing.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RRR_BUILD_FUZZERS needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
add_executable(safetensors_fuzzer safetensors_fuzzer.cpp ${PROJECT_SOURCE_DIR}/rrr/io/safetensors.cpp)
target_include_directories(safetensors_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(safetensors_fuzzer PRIVATE rrr_core nlohmann_json::nlohmann_json)
target_compile_options(safetensors_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
target_link_options(safetensors_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
