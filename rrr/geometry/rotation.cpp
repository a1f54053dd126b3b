#include "rrr/geometry/rotation.h"

#include <cmath>

#include "rrr/core/error.h"

namespace rrr {

Eigen::Quaterniond QuaternionFromMatrix(const Eigen::Matrix3d& r) {
  // scipy's rule: choose the best-conditioned of four formulas.
  const double trace = r(0, 0) + r(1, 1) + r(2, 2);
  const double decision[4] = {r(0, 0), r(1, 1), r(2, 2), trace};
  int choice = 0;
  for (int i = 1; i < 4; ++i) {
    if (decision[i] > decision[choice]) choice = i;
  }
  double q[4];  // x, y, z, w
  if (choice != 3) {
    const int i = choice, j = (i + 1) % 3, k = (j + 1) % 3;
    q[i] = 1.0 - trace + 2.0 * r(i, i);
    q[j] = r(j, i) + r(i, j);
    q[k] = r(k, i) + r(i, k);
    q[3] = r(k, j) - r(j, k);
  } else {
    q[0] = r(2, 1) - r(1, 2);
    q[1] = r(0, 2) - r(2, 0);
    q[2] = r(1, 0) - r(0, 1);
    q[3] = 1.0 + trace;
  }
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return Eigen::Quaterniond(q[3] / norm, q[0] / norm, q[1] / norm, q[2] / norm);
}

Eigen::Matrix3d MatrixFromQuaternion(const Eigen::Quaterniond& quaternion) {
  const double norm = quaternion.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    throw InputError("quaternion", "", "norm is zero or not finite", "a non-zero quaternion");
  }
  return Eigen::Quaterniond(quaternion.coeffs() / norm).toRotationMatrix();
}

Eigen::Quaterniond QuaternionFromXyzw(double x, double y, double z, double w) { return Eigen::Quaterniond(w, x, y, z); }
Eigen::Quaterniond QuaternionFromWxyz(double w, double x, double y, double z) { return Eigen::Quaterniond(w, x, y, z); }
Eigen::Vector4d QuaternionToXyzw(const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()); }
Eigen::Vector4d QuaternionToWxyz(const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()); }

Eigen::Matrix3d MatrixFromAxisAngle(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

Eigen::Vector3d AxisAngleFromMatrix(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q = QuaternionFromMatrix(rotation);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-300) return Eigen::Vector3d::Zero();
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return v * (angle / sin_half);
}

double RotationAngle(const Eigen::Quaterniond& q) { return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w())); }

double RotationAngle(const Eigen::Matrix3d& rotation) { return RotationAngle(QuaternionFromMatrix(rotation)); }

double RotationDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RotationAngle(Eigen::Matrix3d(a.transpose() * b));
}

double DegreesFromRadians(double radians) { return radians * 180.0 / M_PI; }
double RadiansFromDegrees(double degrees) { return degrees * M_PI / 180.0; }

}  // namespace rrr
