# rrr_core: errors, logging, options, files. Depends on nothing else in rrr.
rrr_add_library(rrr_core
  SOURCES error.cpp log.cpp options.cpp file_util.cpp version.cpp process_memory.cpp stop_signal.cpp
  PRIVATE_DEPS yaml-cpp)
target_compile_definitions(rrr_core PRIVATE RRR_VERSION_STRING="${PROJECT_VERSION}")
