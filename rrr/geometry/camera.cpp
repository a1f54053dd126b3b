#include "rrr/geometry/camera.h"

#include <cmath>

#include "rrr/core/error.h"

namespace rrr {

PinholeIntrinsics PinholeIntrinsics::FromMatrix(const Eigen::Matrix3d& k) {
  PinholeIntrinsics p;
  p.fx = k(0, 0);
  p.fy = k(1, 1);
  p.cx = k(0, 2);
  p.cy = k(1, 2);
  return p;
}

Eigen::Matrix3d PinholeIntrinsics::Matrix() const {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = fx;
  k(1, 1) = fy;
  k(0, 2) = cx;
  k(1, 2) = cy;
  return k;
}

Eigen::Vector2d PinholeIntrinsics::Project(const Eigen::Vector3d& p) const {
  return Eigen::Vector2d(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy);
}

Eigen::Vector3d PinholeIntrinsics::Ray(double u, double v) const {
  return Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0);
}

PinholeIntrinsics PinholeIntrinsics::Scaled(double scale_x, double scale_y) const {
  return PinholeIntrinsics{fx * scale_x, fy * scale_y, cx * scale_x, cy * scale_y};
}

PinholeIntrinsics PinholeIntrinsics::Cropped(double left, double top) const {
  return PinholeIntrinsics{fx, fy, cx - left, cy - top};
}

void PinholeIntrinsics::Check(const std::string& source) const {
  if (!(std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy))) {
    throw InputError(source, "intrinsics", "values not finite", "finite fx, fy, cx, cy");
  }
  if (!(fx > 0.0 && fy > 0.0)) {
    throw InputError(source, "intrinsics", "focal length not positive", "fx > 0 and fy > 0");
  }
}

double ZDepthFromRayDistance(double distance, const PinholeIntrinsics& k, double u, double v, double pixel_offset) {
  return distance / k.Ray(u + pixel_offset, v + pixel_offset).norm();
}

std::vector<Eigen::Vector3d> UnprojectDepth(const float* depth, int height, int width, const PinholeIntrinsics& k,
                                            DepthKind kind, const Rigid3* world_from_cam, double pixel_offset,
                                            std::vector<int>* pixel_indices) {
  RRR_CHECK(depth != nullptr && height >= 0 && width >= 0);
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(height) * width);
  if (pixel_indices) pixel_indices->clear();
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const double d = depth[static_cast<std::size_t>(row) * width + col];
      if (!(d > 0.0) || !std::isfinite(d)) continue;
      const Eigen::Vector3d ray = k.Ray(col + pixel_offset, row + pixel_offset);
      const double z = kind == DepthKind::kZDepth ? d : d / ray.norm();
      Eigen::Vector3d point = ray * z;
      if (world_from_cam) point = (*world_from_cam) * point;
      points.push_back(point);
      if (pixel_indices) pixel_indices->push_back(row * width + col);
    }
  }
  return points;
}

}  // namespace rrr
