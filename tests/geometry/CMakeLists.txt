rrr_add_test(test_geometry SOURCES rotation_test.cpp rigid3_test.cpp alignment_test.cpp
  quaternion_average_test.cpp camera_test.cpp DEPS rrr_geometry)
