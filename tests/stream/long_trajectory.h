// A synthetic room-scale camera path of any length for long-stream tests and benchmarks: the camera
// wanders over a 4 m x 3 m area on incommensurate sinusoids (so it keeps revisiting places from new
// angles) and looks along its direction of travel with some wobble. 30 Hz-like steps of ~1 cm.
#pragma once

#include <cmath>

#include "rrr/geometry/rotation.h"
#include "rrr/geometry/trajectory.h"

namespace rrr::testing {

inline Trajectory LongRoomTrajectory(int frames) {
  Trajectory t;
  for (int k = 0; k < frames; ++k) {
    const double s = 0.004 * k;
    const Eigen::Vector3d c(2.0 * std::sin(s), 1.5 * std::sin(1.618 * s + 0.3), 0.2 * std::sin(2.7 * s));
    const double yaw = std::atan2(1.5 * 1.618 * std::cos(1.618 * s + 0.3), 2.0 * std::cos(s)) + 0.3 * std::sin(5.1 * s);
    // OpenCV camera (z forward) looking horizontally along yaw: world z is up.
    const Eigen::Matrix3d level = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
    const Eigen::Matrix3d r = MatrixFromAxisAngle(Eigen::Vector3d(0, 0, yaw)) * level *
                              MatrixFromAxisAngle(Eigen::Vector3d(0.1 * std::sin(3.3 * s), 0, 0));
    t.Append(k / 30.0, Rigid3(r, c));
  }
  return t;
}

}  // namespace rrr::testing
