# rrr_export: what is made from a finished output folder of `rrr reconstruct` (its per-frame
# files): the COLMAP model with fused tracks, nerfstudio's transforms.json, a point cloud, pictures,
# a glTF scene. Torch-free; the reconstruction writer calls it at the end of a run, `rrr convert`
# on a folder afterwards.
rrr_add_library(rrr_export
  SOURCES output_folder.cpp track_fusion.cpp exporters.cpp pictures.cpp gltf_scene.cpp
  DEPS rrr_io rrr_geometry rrr_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
