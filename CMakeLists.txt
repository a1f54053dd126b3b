# rrr: native C++17 / LibTorch framework for R^3 streaming 3D reconstruction.
# One project; every folder is its own library target (or targets), in the dependency order of
# docs/architecture.md: core -> geometry -> io -> export -> viewer -> model -> refine -> stream ->
# reconstruct -> data_loaders -> train -> eval -> cli.
cmake_minimum_required(VERSION 3.18)
project(rrr VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RRR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RRR_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(RRR_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
# all: every module (Debian 12 / 13 with scripts/setup.sh's packages). network: the network, the
# training core and their checks alone -- core, geometry, io (without image codecs and .npz), model,
# train's data-free core, their suites, network_bench and network_train_check -- which need only LibTorch,
# Eigen, yaml-cpp, nlohmann-json, CLI11 and GoogleTest, not OpenCV, HDF5, libzip, Ceres or Open3D
# (scripts/gpu_check.sh builds it on GPU machines that have PyTorch and nothing else).
set(RRR_MODULES all CACHE STRING "Which modules to build: all or network")
set_property(CACHE RRR_MODULES PROPERTY STRINGS all network)
if(NOT RRR_MODULES MATCHES "^(all|network)$")
  message(FATAL_ERROR "RRR_MODULES is '${RRR_MODULES}'; expected all or network")
endif()

find_program(RRR_CCACHE ccache)
if(RRR_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RRR_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RrrDependencies)
include(RrrTargets)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(rrr/core)
add_subdirectory(rrr/geometry)
add_subdirectory(rrr/io)
add_subdirectory(rrr/model)
if(RRR_MODULES STREQUAL "all")
  add_subdirectory(rrr/refine)
  add_subdirectory(rrr/export)
  add_subdirectory(rrr/viewer)
  add_subdirectory(rrr/stream)
  add_subdirectory(rrr/reconstruct)
  add_subdirectory(data_loaders)
endif()
add_subdirectory(train)
if(RRR_MODULES STREQUAL "all")
  add_subdirectory(eval)
  add_subdirectory(rrr/cli)
endif()

if(RRR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Fuzz targets: libFuzzer executables with RRR_BUILD_FUZZERS, else their corpus replays in the tests.
if((RRR_BUILD_FUZZERS OR RRR_BUILD_TESTS) AND RRR_MODULES STREQUAL "all")
  add_subdirectory(tests/fuzz)
endif()
