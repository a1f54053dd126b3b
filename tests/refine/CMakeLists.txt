rrr_add_test(test_refine SOURCES pose_graph_test.cpp DEPS rrr_refine)
# The Ceres cross-check links Ceres privately; the library itself never does.
rrr_add_test(test_refine_ceres SOURCES ceres_cross_check_test.cpp DEPS rrr_refine Ceres::ceres)
