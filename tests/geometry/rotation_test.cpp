#include "rrr/geometry/rotation.h"

#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "test_util.h"

namespace rrr {
namespace {

double QuaternionDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

TEST(Rotation, QuaternionMatrixRoundTrip) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Quaterniond q = testing::RandomQuaternion(rng);
    const Eigen::Matrix3d r = MatrixFromQuaternion(q);
    EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    EXPECT_LT(QuaternionDistance(QuaternionFromMatrix(r), q), 1e-14);
  }
}

TEST(Rotation, MatrixToQuaternionIsAccurateNearPi) {
  // 180-degree rotations about arbitrary axes: the trace formula alone breaks down here.
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d axis = testing::RandomVector(rng).normalized();
    const double angle = M_PI - 1e-9 * i;
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Quaterniond expected(Eigen::AngleAxisd(angle, axis));
    EXPECT_LT(QuaternionDistance(QuaternionFromMatrix(r), expected), 1e-12);
    EXPECT_NEAR(RotationAngle(r), angle, 1e-12);
  }
}

TEST(Rotation, QuaternionOfANonUnitInputIsNormalised) {
  const Eigen::Quaterniond q(2.0, 0.0, 0.0, 2.0);  // 90 degrees about z, norm 2.83
  const Eigen::Matrix3d r = MatrixFromQuaternion(q);
  EXPECT_NEAR(r(0, 1), -1.0, 1e-15);
  EXPECT_NEAR(r(1, 0), 1.0, 1e-15);
  EXPECT_THROW(MatrixFromQuaternion(Eigen::Quaterniond(0, 0, 0, 0)), InputError);
  EXPECT_THROW(MatrixFromQuaternion(Eigen::Quaterniond(NAN, 0, 0, 1)), InputError);
}

TEST(Rotation, ComponentOrdersAreExplicit) {
  const Eigen::Quaterniond q = QuaternionFromXyzw(0.1, 0.2, 0.3, 0.9);
  EXPECT_EQ(q.w(), 0.9);
  EXPECT_EQ(q.x(), 0.1);
  EXPECT_EQ(QuaternionToWxyz(q), Eigen::Vector4d(0.9, 0.1, 0.2, 0.3));
  EXPECT_EQ(QuaternionToXyzw(QuaternionFromWxyz(0.9, 0.1, 0.2, 0.3)), Eigen::Vector4d(0.1, 0.2, 0.3, 0.9));
}

TEST(Rotation, AxisAngleRoundTrip) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d axis = testing::RandomVector(rng).normalized();
    const double angle = (i + 0.5) / 500.0 * M_PI;  // (0, pi)
    const Eigen::Vector3d v = axis * angle;
    EXPECT_LT((AxisAngleFromMatrix(MatrixFromAxisAngle(v)) - v).norm(), 1e-12);
  }
  EXPECT_EQ(AxisAngleFromMatrix(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
  EXPECT_EQ(MatrixFromAxisAngle(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
}

TEST(Rotation, SmallAnglesKeepRelativePrecision) {
  // acos((trace - 1) / 2) would return 0 or ~1.5e-8 here; the quaternion path keeps 1e-10.
  const double angle = 1e-10;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(RotationAngle(r) / angle, 1.0, 1e-6);
  EXPECT_NEAR(DegreesFromRadians(M_PI), 180.0, 1e-13);
  EXPECT_NEAR(RadiansFromDegrees(90.0), M_PI / 2, 1e-15);
}

TEST(Rotation, DistanceBetweenRotations) {
  const Eigen::Matrix3d a = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d b = Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(RotationDistance(a, b), 0.5, 1e-14);
}

}  // namespace
}  // namespace rrr
