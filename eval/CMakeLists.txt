# rrr_eval: metrics and benchmark runners. Sits above every other library target.
rrr_add_library(rrr_eval
  SOURCES trajectory_metrics.cpp
  DEPS rrr_io
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
