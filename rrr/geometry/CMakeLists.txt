# rrr_geometry: rotations, SE(3)/Sim(3), Umeyama, quaternion averaging, pinhole cameras,
# trajectories, dense RGB-D alignment. Eigen only, double precision. Depends on rrr_core.
rrr_add_library(rrr_geometry
  SOURCES rotation.cpp rigid3.cpp alignment.cpp quaternion_average.cpp camera.cpp trajectory.cpp rgbd_alignment.cpp
  DEPS rrr_core Eigen3::Eigen)
# rrr_geometry_torch: the one tensor <-> Eigen bridge (network outputs -> geometry), kept out of
# rrr_geometry so the Eigen-only code does not pull in LibTorch.
rrr_add_library(rrr_geometry_torch SOURCES tensor_bridge.cpp DEPS rrr_geometry ${TORCH_LIBRARIES})
