# rrr_refine: confidence-weighted pose-graph refinement, solved by Ceres (torch-free, Eigen,
# double). Depends on rrr_geometry.
rrr_add_library(rrr_refine
  SOURCES refine_options.cpp pose_graph.cpp
  DEPS rrr_geometry Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)
