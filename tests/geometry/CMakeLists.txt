rrr_add_test(test_geometry SOURCES rotation_test.cpp rigid3_test.cpp alignment_test.cpp
  quaternion_average_test.cpp camera_test.cpp DEPS rrr_geometry)
# Dense RGB-D alignment on the synthetic renderer's exact frames.
rrr_add_test(test_rgbd_alignment SOURCES rgbd_alignment_test.cpp DEPS rrr_geometry rrr_data opencv_core)
