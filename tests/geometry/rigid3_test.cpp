#include "rrr/geometry/rigid3.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace rrr {
namespace {

Rigid3 RandomRigid(std::mt19937_64& rng) {
  return Rigid3(testing::RandomQuaternion(rng), testing::RandomVector(rng, 3.0));
}

TEST(Rigid3, InverseComposesToIdentity) {
  std::mt19937_64 rng(4);
  for (int i = 0; i < 100; ++i) {
    const Rigid3 t = RandomRigid(rng);
    const Rigid3 id = t * t.Inverse();
    EXPECT_LT((id.Matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-13);
    EXPECT_LT((t.Inverse().Matrix() - t.Matrix().inverse()).norm(), 1e-12);
  }
}

TEST(Rigid3, InverseIsTheSE3InverseForNonOrthonormalRotations) {
  // KITTI files hold rotations orthonormal only to ~1e-7; evo inverts them as [R^T | -R^T t].
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r(0, 1) = 1e-6;
  const Rigid3 t(r, Eigen::Vector3d(1, 2, 3));
  const Rigid3 inv = t.Inverse();
  EXPECT_EQ(inv.rotation(), r.transpose());
  EXPECT_EQ(inv.translation(), -(r.transpose() * Eigen::Vector3d(1, 2, 3)));
}

TEST(Rigid3, CompositionAppliesRightFirst) {
  std::mt19937_64 rng(5);
  const Rigid3 world_from_a = RandomRigid(rng);
  const Rigid3 a_from_b = RandomRigid(rng);
  const Eigen::Vector3d point_in_b = testing::RandomVector(rng);
  EXPECT_LT(((world_from_a * a_from_b) * point_in_b - world_from_a * (a_from_b * point_in_b)).norm(), 1e-12);
}

TEST(Rigid3, RelativePoseOfTwoPoses) {
  std::mt19937_64 rng(6);
  const Rigid3 world_from_a = RandomRigid(rng);
  const Rigid3 world_from_b = RandomRigid(rng);
  const Rigid3 a_from_b = RelativePose(world_from_a, world_from_b);
  EXPECT_LT(((world_from_a * a_from_b).Matrix() - world_from_b.Matrix()).norm(), 1e-12);
}

TEST(Rigid3, MatrixForms) {
  std::mt19937_64 rng(7);
  const Rigid3 t = RandomRigid(rng);
  EXPECT_EQ(Rigid3::FromMatrix(t.Matrix()).Matrix(), t.Matrix());
  EXPECT_EQ(Rigid3::FromMatrix(t.Matrix3x4()).Matrix(), t.Matrix());
  EXPECT_LT((Rigid3(t.quaternion(), t.translation()).Matrix() - t.Matrix()).norm(), 1e-14);
}

TEST(Sim3, InverseComposeApply) {
  std::mt19937_64 rng(8);
  const Sim3 s(2.5, testing::RandomQuaternion(rng).toRotationMatrix(), testing::RandomVector(rng));
  const Eigen::Vector3d p = testing::RandomVector(rng);
  EXPECT_LT((s.Inverse() * (s * p) - p).norm(), 1e-13);
  EXPECT_LT(((s * s.Inverse()).Matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-13);
  EXPECT_LT(((s * s) * p - s * (s * p)).norm(), 1e-12);
  EXPECT_LT((s.Matrix() * p.homogeneous()).head<3>().isApprox(s * p) ? 0.0 : 1.0, 0.5);
}

TEST(Sim3, TransformPoseScalesTranslationThenRotates) {
  std::mt19937_64 rng(9);
  const Sim3 s(0.5, testing::RandomQuaternion(rng).toRotationMatrix(), testing::RandomVector(rng));
  const Rigid3 pose = RandomRigid(rng);
  const Rigid3 moved = s.TransformPose(pose);
  EXPECT_LT((moved.translation() - s * pose.translation()).norm(), 1e-13);
  EXPECT_LT((moved.rotation() - s.rotation() * pose.rotation()).norm(), 1e-14);
}

}  // namespace
}  // namespace rrr
