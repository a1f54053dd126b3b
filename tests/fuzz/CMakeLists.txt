# Fuzz targets (tests/fuzz/fuzz_target.h), one per reader of untrusted input, each with a seed
# corpus of real files in tests/fuzz/corpus/<name>/.
# - -DRRR_BUILD_FUZZERS=ON (clang): libFuzzer executables <name>_fuzzer, the parser's sources
#   compiled in with coverage and ASan / UBSan so that they guide the fuzzing (scripts/fuzz.sh).
# - Otherwise, in a test build: fuzz_replay_<name>, the same target over its corpus without
#   libFuzzer, registered with ctest as FuzzCorpusReplay.<name> (findings stay fixed).
function(rrr_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "SOURCE" "PARSER_SOURCES;FUZZ_DEPS;REPLAY_DEPS;DEFINITIONS" ${ARGN})
  if(RRR_BUILD_FUZZERS)
    set(target ${name}_fuzzer)
    add_executable(${target} ${ARG_SOURCE} ${ARG_PARSER_SOURCES})
    target_link_libraries(${target} PRIVATE ${ARG_FUZZ_DEPS})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    set(target fuzz_replay_${name})
    add_executable(${target} ${ARG_SOURCE} replay_main.cpp)
    target_link_libraries(${target} PRIVATE ${ARG_REPLAY_DEPS})
    add_test(NAME FuzzCorpusReplay.${name} COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(FuzzCorpusReplay.${name} PROPERTIES TIMEOUT 120)
  endif()
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE ${ARG_DEFINITIONS})
endfunction()

if(RRR_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RRR_BUILD_FUZZERS needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
set(io ${PROJECT_SOURCE_DIR}/rrr/io)
rrr_add_fuzz_target(safetensors SOURCE safetensors_fuzzer.cpp PARSER_SOURCES ${io}/safetensors.cpp
  FUZZ_DEPS rrr_core nlohmann_json::nlohmann_json REPLAY_DEPS rrr_io)
rrr_add_fuzz_target(npy SOURCE npy_fuzzer.cpp PARSER_SOURCES ${io}/npy.cpp ${io}/npz.cpp
  FUZZ_DEPS rrr_core libzip::zip REPLAY_DEPS rrr_io)
rrr_add_fuzz_target(ply SOURCE ply_fuzzer.cpp PARSER_SOURCES ${io}/ply.cpp FUZZ_DEPS rrr_core Eigen3::Eigen REPLAY_DEPS rrr_io)
rrr_add_fuzz_target(colmap_text SOURCE colmap_fuzzer.cpp PARSER_SOURCES ${io}/colmap_model.cpp ${io}/text_format.cpp
  FUZZ_DEPS rrr_geometry rrr_core REPLAY_DEPS rrr_io)
rrr_add_fuzz_target(colmap_binary SOURCE colmap_fuzzer.cpp PARSER_SOURCES ${io}/colmap_model.cpp ${io}/text_format.cpp
  FUZZ_DEPS rrr_geometry rrr_core REPLAY_DEPS rrr_io DEFINITIONS RRR_COLMAP_BINARY)
rrr_add_fuzz_target(trajectory SOURCE trajectory_fuzzer.cpp PARSER_SOURCES ${io}/trajectory_io.cpp ${io}/text_format.cpp
  FUZZ_DEPS rrr_geometry rrr_core REPLAY_DEPS rrr_io)
rrr_add_fuzz_target(options SOURCE options_fuzzer.cpp PARSER_SOURCES ${PROJECT_SOURCE_DIR}/rrr/core/options.cpp
  FUZZ_DEPS rrr_stream rrr_core yaml-cpp REPLAY_DEPS rrr_stream rrr_core)
set(eval ${PROJECT_SOURCE_DIR}/eval)
rrr_add_fuzz_target(run_outputs SOURCE run_outputs_fuzzer.cpp
  PARSER_SOURCES ${eval}/benchmark_common.cpp ${eval}/benchmark_pose.cpp ${eval}/benchmark_robustness.cpp
  FUZZ_DEPS rrr_eval rrr_data rrr_io nlohmann_json::nlohmann_json opencv_imgproc
  REPLAY_DEPS rrr_eval_benchmarks rrr_eval rrr_data nlohmann_json::nlohmann_json)
rrr_add_fuzz_target(image SOURCE image_fuzzer.cpp PARSER_SOURCES ${io}/image_io.cpp
  FUZZ_DEPS rrr_core opencv_imgcodecs opencv_imgproc opencv_core REPLAY_DEPS rrr_io)
# The dataset readers' metadata parsers, through the readers on scratch datasets
# (dataset_fixture.h): the readers, their shared helpers and the conversions they call are
# instrumented; rrr_data supplies the rest of the data layer (registry, sequences).
set(data ${PROJECT_SOURCE_DIR}/data_loaders)
set(dataset_deps rrr_data hdf5::hdf5 ${HDF5_C_LIBRARY_z} nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
rrr_add_fuzz_target(dataset_json SOURCE dataset_json_fuzzer.cpp
  PARSER_SOURCES ${data}/readers/dl3dv.cpp ${data}/eval_readers/dl3dv_benchmark.cpp ${data}/readers/co3d.cpp
    ${data}/readers/dynamic_replica.cpp ${data}/readers/pytorch3d_annotations.cpp ${data}/readers/mvs_synth.cpp
    ${data}/readers/omniworld.cpp ${data}/readers/scannetpp.cpp ${data}/readers/wildrgbd.cpp
    ${data}/readers/reader_util.cpp ${data}/conversions.cpp ${data}/conversions_extra.cpp
  FUZZ_DEPS ${dataset_deps} REPLAY_DEPS rrr_data nlohmann_json::nlohmann_json)
rrr_add_fuzz_target(dataset_text SOURCE dataset_text_fuzzer.cpp
  PARSER_SOURCES ${data}/readers/arkitscenes.cpp ${data}/readers/ase.cpp ${data}/readers/hypersim.cpp
    ${data}/readers/mapfree.cpp ${data}/readers/scannet.cpp ${data}/readers/spring.cpp ${data}/readers/tartanair.cpp
    ${data}/readers/vkitti2.cpp ${data}/readers/wildrgbd.cpp ${data}/eval_readers/tum_rgbd.cpp
    ${data}/eval_readers/seven_scenes.cpp ${data}/eval_readers/nrgbd.cpp ${data}/eval_readers/sintel.cpp
    ${data}/eval_readers/eth3d.cpp ${data}/eval_readers/colmap_scene.cpp
    ${data}/readers/reader_util.cpp ${data}/conversions.cpp ${data}/conversions_extra.cpp
    ${io}/text_format.cpp ${io}/trajectory_io.cpp ${io}/colmap_model.cpp
  FUZZ_DEPS ${dataset_deps} REPLAY_DEPS rrr_data nlohmann_json::nlohmann_json)
set(stream ${PROJECT_SOURCE_DIR}/rrr/stream)
rrr_add_fuzz_target(backend_journal SOURCE backend_journal_fuzzer.cpp
  PARSER_SOURCES ${stream}/backend_journal.cpp ${stream}/stream_backend.cpp ${stream}/fallback_fusion.cpp
  FUZZ_DEPS rrr_stream rrr_core REPLAY_DEPS rrr_stream)
rrr_add_fuzz_target(ppm_stream SOURCE ppm_stream_fuzzer.cpp PARSER_SOURCES ${stream}/frame_source.cpp
  FUZZ_DEPS rrr_io rrr_core opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio REPLAY_DEPS rrr_frame_source)
rrr_add_fuzz_target(known_intrinsics SOURCE known_intrinsics_fuzzer.cpp
  PARSER_SOURCES ${io}/known_intrinsics.cpp ${io}/colmap_model.cpp ${io}/text_format.cpp ${io}/npy.cpp
  FUZZ_DEPS rrr_geometry rrr_core REPLAY_DEPS rrr_io)
