# rrr_stream: the torch-free streaming back-end (context policy, keyframe bank, culling,
# aggregation, outlier gate, segments, facade) and the trajectory stream simulator.
# Depends on rrr_refine -> rrr_geometry -> rrr_core; never on the model.
rrr_add_library(rrr_stream
  SOURCES stream_options.cpp pose_aggregation.cpp keyframe_culling.cpp keyframe_bank.cpp context_policy.cpp
    outlier_gate.cpp segment_manager.cpp fallback_fusion.cpp metric_scale.cpp stream_backend.cpp backend_journal.cpp stream_simulator.cpp
  DEPS rrr_refine rrr_geometry rrr_core Eigen3::Eigen)

# rrr_reconstruct: the streaming reconstructor on the network (frame sources, the network +
# KV cache + back-end loop, full-context mode, incremental output writer, run statistics).
# Unlike rrr_stream it links torch (through rrr_model), OpenCV and Open3D-free rrr_io.
# rrr_frame_source: the frame sources alone (torch-free: OpenCV and rrr_io), so that the fuzz
# replay of the PPM stream reader does not link LibTorch.
rrr_add_library(rrr_frame_source
  SOURCES frame_source.cpp metric_depth.cpp
  DEPS rrr_io rrr_core
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
rrr_add_library(rrr_reconstruct
  SOURCES run_stats.cpp reconstructor.cpp reconstruction_writer.cpp metric_network.cpp
    reconstruct_run.cpp
  DEPS rrr_stream rrr_refine rrr_model rrr_io rrr_export rrr_frame_source
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
target_precompile_headers(rrr_reconstruct PRIVATE <torch/torch.h>)
add_executable(stream_example examples/stream_example.cpp)
target_link_libraries(stream_example PRIVATE rrr_reconstruct)
set_target_properties(stream_example PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
