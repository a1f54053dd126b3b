# rrr_stream: the torch-free streaming back-end (context policy, keyframe bank, culling,
# aggregation, outlier gate, segments, facade) and the trajectory stream simulator.
# Depends on rrr_refine -> rrr_geometry -> rrr_core; never on the model.
rrr_add_library(rrr_stream
  SOURCES stream_options.cpp pose_aggregation.cpp keyframe_culling.cpp keyframe_bank.cpp context_policy.cpp
    outlier_gate.cpp segment_manager.cpp stream_backend.cpp stream_simulator.cpp
  DEPS rrr_refine rrr_geometry rrr_core Eigen3::Eigen)
