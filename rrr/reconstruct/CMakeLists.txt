# rrr/reconstruct: the reconstructor -- the network, its KV cache and the rrr/stream back-end run
# frame by frame on real input -- with its frame sources and writers. Unlike rrr/stream it links
# LibTorch (through rrr_model) and OpenCV.
# rrr_frame_source: the frame sources and metric-depth readers alone (OpenCV and rrr_io, no
# LibTorch), so that the fuzz replay of the PPM stream reader does not link LibTorch.
# rrr_reconstruct: the reconstructor (streaming and full-context), the incremental output writer,
# run statistics, the DA3-Metric runner and the whole `rrr reconstruct` job (reconstruct_run).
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
