# rrr_io: file formats (text, trajectories, safetensors, npy/npz, PLY, COLMAP, images). Depends
# on rrr_core and rrr_geometry. The network-only build (RRR_MODULES network) leaves out the two
# formats that need OpenCV and libzip: image files and .npz archives.
rrr_add_library(rrr_io
  SOURCES text_format.cpp trajectory_io.cpp
    pil_resize.cpp image_preprocess.cpp
    npy.cpp ply.cpp colmap_model.cpp known_intrinsics.cpp
    safetensors.cpp
  DEPS rrr_geometry
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
if(RRR_MODULES STREQUAL "all")
  target_sources(rrr_io PRIVATE npz.cpp image_io.cpp)
  target_link_libraries(rrr_io PRIVATE libzip::zip opencv_imgcodecs opencv_imgproc opencv_core)
endif()
