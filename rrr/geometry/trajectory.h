// rrr/geometry/trajectory: a sequence of stamped camera poses.
#pragma once

#include <vector>

#include "rrr/geometry/rigid3.h"

namespace rrr {

struct Trajectory {
  std::vector<double> timestamps;      // seconds (TUM) or frame indices; same length as poses
  std::vector<Rigid3> world_from_cam;  // camera-to-world poses, OpenCV camera axes

  std::size_t size() const { return world_from_cam.size(); }
  bool empty() const { return world_from_cam.empty(); }
  void Append(double timestamp, const Rigid3& pose) {
    timestamps.push_back(timestamp);
    world_from_cam.push_back(pose);
  }
  std::vector<Eigen::Vector3d> Positions() const;
  // Sum of distances between consecutive camera centres.
  double PathLength() const;
};

}  // namespace rrr
