# The `rrr` program: thin subcommands over the libraries (CLI11). One cmd_<name>.cpp per
# subcommand, compiled once into rrr_cli (which the program and the CLI tests link); add yours to
# the source list and your library to the link list.
rrr_add_library(rrr_cli SOURCES
  help_format.cpp
  cmd_eval_traj.cpp
  cmd_model_info.cpp
  cmd_plot_log.cpp
  cmd_forward.cpp
  cmd_eval_depth.cpp
  cmd_eval_pointmap.cpp
  cmd_synth.cpp
  cmd_data_check.cpp
  cmd_simulate_stream.cpp
  cmd_reconstruct.cpp
  cmd_export.cpp
  cmd_train.cpp
  cmd_eval_pairs.cpp
  cmd_demo.cpp
  cmd_eval.cpp
  cmd_convert.cpp
  cmd_view.cpp
  DEPS
  rrr_eval_reconstruct
  rrr_eval_benchmarks
  rrr_eval_pairs
  rrr_eval_demo
  rrr_eval
  rrr_trainer
  rrr_train
  rrr_model
  rrr_data
  rrr_reconstruct
  rrr_export
  rrr_viewer
  rrr_stream
  rrr_io
  rrr_core
  CLI11::CLI11
)
add_executable(rrr main.cpp)
target_link_libraries(rrr PRIVATE rrr_cli)
set_target_properties(rrr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# `rrr demo`'s default checkpoint: the one bundled in the source tree, found from any folder.
set_source_files_properties(cmd_demo.cpp PROPERTIES COMPILE_DEFINITIONS
  RRR_BUNDLED_CHECKPOINT="${PROJECT_SOURCE_DIR}/models/r3_tiny_synthetic.safetensors")
