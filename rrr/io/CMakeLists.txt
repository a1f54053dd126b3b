# rrr_io: file formats (trajectories; later safetensors, npy/npz, PLY, COLMAP). Depends on
# rrr_core and rrr_geometry.
rrr_add_library(rrr_io
  SOURCES text_format.cpp trajectory_io.cpp
    pil_resize.cpp image_preprocess.cpp
    npy.cpp npz.cpp ply.cpp colmap_model.cpp image_io.cpp known_intrinsics.cpp
    safetensors.cpp
  DEPS rrr_geometry
  PRIVATE_DEPS nlohmann_json::nlohmann_json
    libzip::zip
    opencv_imgcodecs opencv_imgproc opencv_core)
