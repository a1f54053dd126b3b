// rrr/geometry/rigid3: SE(3) and Sim(3) transforms.
//
// Transforms are named target_from_source: `world_from_cam` maps camera coordinates to
// world coordinates (the camera pose, c2w); `cam_from_world` is its inverse (w2c). The
// rotation is kept as the 3x3 matrix it was given (files such as KITTI's hold matrices
// that are orthonormal only to ~1e-7), and the inverse is always [R^T | -R^T t], the
// SE(3) inverse evo uses, never a general matrix inverse.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rrr {

class Rigid3 {
 public:
  Rigid3() : rotation_(Eigen::Matrix3d::Identity()), translation_(Eigen::Vector3d::Zero()) {}
  Rigid3(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation)
      : rotation_(rotation), translation_(translation) {}
  Rigid3(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation);

  static Rigid3 Identity() { return Rigid3(); }
  // From the top 3x4 of a 4x4 matrix, or a 3x4 [R | t].
  static Rigid3 FromMatrix(const Eigen::Matrix4d& matrix);
  static Rigid3 FromMatrix(const Eigen::Matrix<double, 3, 4>& matrix);

  const Eigen::Matrix3d& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Matrix3d& rotation() { return rotation_; }
  Eigen::Vector3d& translation() { return translation_; }
  Eigen::Quaterniond quaternion() const;  // unit quaternion of rotation()

  Eigen::Matrix4d Matrix() const;
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;

  Rigid3 Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return rotation_ * point + translation_; }
  // Composition: (a_from_b * b_from_c) = a_from_c.
  Rigid3 operator*(const Rigid3& other) const {
    return Rigid3(rotation_ * other.rotation_, rotation_ * other.translation_ + translation_);
  }
  bool AllFinite() const { return rotation_.allFinite() && translation_.allFinite(); }

 private:
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d translation_;
};

// a_from_b from two poses in a common frame: world_from_a^-1 * world_from_b.
Rigid3 RelativePose(const Rigid3& world_from_a, const Rigid3& world_from_b);

// x -> scale * R x + t.
class Sim3 {
 public:
  Sim3() = default;
  Sim3(double scale, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation)
      : scale_(scale), rotation_(rotation), translation_(translation) {}

  static Sim3 Identity() { return Sim3(); }
  double scale() const { return scale_; }
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Matrix4d Matrix() const;

  Sim3 Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return scale_ * (rotation_ * point) + translation_; }
  Sim3 operator*(const Sim3& other) const;
  // Applies the similarity to a pose, as evo's align does: the pose's translation is scaled
  // first, then the pose is left-multiplied by [R | t]. The result is again rigid.
  Rigid3 TransformPose(const Rigid3& pose) const;

 private:
  double scale_ = 1.0;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
};

}  // namespace rrr
