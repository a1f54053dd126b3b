#include "rrr/geometry/trajectory.h"

namespace rrr {

std::vector<Eigen::Vector3d> Trajectory::Positions() const {
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(world_from_cam.size());
  for (const auto& pose : world_from_cam) positions.push_back(pose.translation());
  return positions;
}

double Trajectory::PathLength() const {
  double length = 0.0;
  for (std::size_t i = 1; i < world_from_cam.size(); ++i) {
    length += (world_from_cam[i].translation() - world_from_cam[i - 1].translation()).norm();
  }
  return length;
}

}  // namespace rrr
