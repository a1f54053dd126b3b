# rrr_refine: confidence-weighted pose-graph refinement with our own L-BFGS (torch-free, Eigen,
# double). Depends on rrr_geometry. Ceres appears only in tests/refine and tests/bench.
rrr_add_library(rrr_refine
  SOURCES refine_options.cpp lbfgs.cpp pose_graph.cpp
  DEPS rrr_geometry Eigen3::Eigen)
