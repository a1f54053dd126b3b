rrr_add_test(test_io SOURCES trajectory_io_test.cpp DEPS rrr_io)
rrr_add_test(test_io_safetensors SOURCES safetensors_test.cpp DEPS rrr_io)
rrr_add_test(test_io_formats SOURCES npy_npz_test.cpp ply_test.cpp colmap_model_test.cpp
  image_io_test.cpp known_intrinsics_test.cpp DEPS rrr_io libzip::zip)
rrr_add_test(test_io_preprocess SOURCES pil_resize_test.cpp DEPS rrr_io)
