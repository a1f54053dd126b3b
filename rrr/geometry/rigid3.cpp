#include "rrr/geometry/rigid3.h"

#include "rrr/geometry/rotation.h"

namespace rrr {

Rigid3::Rigid3(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
    : rotation_(MatrixFromQuaternion(rotation)), translation_(translation) {}

Rigid3 Rigid3::FromMatrix(const Eigen::Matrix4d& m) {
  return Rigid3(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
}
Rigid3 Rigid3::FromMatrix(const Eigen::Matrix<double, 3, 4>& m) { return Rigid3(m.leftCols<3>(), m.col(3)); }

Eigen::Quaterniond Rigid3::quaternion() const { return QuaternionFromMatrix(rotation_); }

Eigen::Matrix4d Rigid3::Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation_;
  m.topRightCorner<3, 1>() = translation_;
  return m;
}

Eigen::Matrix<double, 3, 4> Rigid3::Matrix3x4() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = rotation_;
  m.col(3) = translation_;
  return m;
}

Rigid3 Rigid3::Inverse() const {
  const Eigen::Matrix3d rt = rotation_.transpose();
  return Rigid3(rt, -(rt * translation_));
}

Rigid3 RelativePose(const Rigid3& world_from_a, const Rigid3& world_from_b) {
  return world_from_a.Inverse() * world_from_b;
}

Eigen::Matrix4d Sim3::Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale_ * rotation_;
  m.topRightCorner<3, 1>() = translation_;
  return m;
}

Sim3 Sim3::Inverse() const {
  const Eigen::Matrix3d rt = rotation_.transpose();
  return Sim3(1.0 / scale_, rt, -(rt * translation_) / scale_);
}

Sim3 Sim3::operator*(const Sim3& other) const {
  return Sim3(scale_ * other.scale_, rotation_ * other.rotation_,
              scale_ * (rotation_ * other.translation_) + translation_);
}

Rigid3 Sim3::TransformPose(const Rigid3& pose) const {
  return Rigid3(rotation_ * pose.rotation(), rotation_ * (scale_ * pose.translation()) + translation_);
}

}  // namespace rrr
