// rrr/geometry/camera: pinhole intrinsics and depth unprojection.
//
// Pixel coordinates: (u, v) = (column, row). By default pixel (u, v) is the point
// (u, v) itself, as DA3 and R^3 unproject their depth maps (integer coordinates, no +0.5);
// datasets that use pixel centres (HyperSim, OmniWorld) pass pixel_offset = 0.5.
// Depth is either z-depth (distance along the optical axis) or ray distance (Euclidean
// distance from the camera centre, as HyperSim and ASE store it).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "rrr/geometry/rigid3.h"

namespace rrr {

struct PinholeIntrinsics {
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;

  static PinholeIntrinsics FromMatrix(const Eigen::Matrix3d& k);
  Eigen::Matrix3d Matrix() const;
  // Point in camera coordinates -> pixel. z must be positive.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_cam) const;
  // Pixel -> direction (x, y, 1) in camera coordinates.
  Eigen::Vector3d Ray(double u, double v) const;
  // The intrinsics after resizing the image by (scale_x, scale_y) about the pixel grid's
  // origin, and after cropping `left` columns and `top` rows away.
  PinholeIntrinsics Scaled(double scale_x, double scale_y) const;
  PinholeIntrinsics Cropped(double left, double top) const;
  // Throws InputError(source, ...) unless focal lengths are positive and all values finite.
  void Check(const std::string& source) const;
};

enum class DepthKind { kZDepth, kRayDistance };

// z-depth of a pixel whose ray distance is `distance`.
double ZDepthFromRayDistance(double distance, const PinholeIntrinsics& intrinsics, double u, double v,
                             double pixel_offset = 0.0);

// Unprojects a row-major H x W depth map. Pixels with depth <= 0 or not finite are skipped
// (their index is not reported); `pixel_indices`, if given, receives row * W + col of each
// point. Points are in camera coordinates, or in world coordinates when world_from_cam is
// given.
std::vector<Eigen::Vector3d> UnprojectDepth(const float* depth, int height, int width,
                                            const PinholeIntrinsics& intrinsics, DepthKind kind,
                                            const Rigid3* world_from_cam = nullptr, double pixel_offset = 0.0,
                                            std::vector<int>* pixel_indices = nullptr);

}  // namespace rrr
