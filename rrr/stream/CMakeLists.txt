# rrr/stream: the torch-free streaming back-end (context policy, keyframe bank, culling,
# aggregation, outlier gate, segments and their fallbacks, metric-scale fit, the facade and its
# journal) and the trajectory stream simulator.
# Depends on rrr_refine -> rrr_geometry -> rrr_core; never on the model.
rrr_add_library(rrr_stream
  SOURCES stream_options.cpp pose_aggregation.cpp keyframe_culling.cpp keyframe_bank.cpp context_policy.cpp
    outlier_gate.cpp segment_manager.cpp fallback_fusion.cpp metric_scale.cpp stream_backend.cpp backend_journal.cpp stream_simulator.cpp
  DEPS rrr_refine rrr_geometry rrr_core Eigen3::Eigen)
