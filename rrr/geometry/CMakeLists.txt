# rrr_geometry: rotations, SE(3)/Sim(3), Umeyama, quaternion averaging, pinhole cameras,
# trajectories. Eigen only, double precision. Depends on rrr_core.
rrr_add_library(rrr_geometry
  SOURCES rotation.cpp rigid3.cpp alignment.cpp quaternion_average.cpp camera.cpp trajectory.cpp
  DEPS rrr_core Eigen3::Eigen)
