#include "rrr/geometry/quaternion_average.h"

#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"
#include "test_util.h"

namespace rrr {
namespace {

TEST(QuaternionAverage, SignFlippedCopiesAverageToTheSameRotation) {
  std::mt19937_64 rng(13);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Quaterniond q = testing::RandomQuaternion(rng);
    const Eigen::Quaterniond flipped(-q.w(), -q.x(), -q.y(), -q.z());
    const Eigen::Quaterniond avg = AverageQuaternions({q, flipped, q, flipped}, {1.0, 2.0, 0.5, 3.0});
    EXPECT_LT(RotationDistance(MatrixFromQuaternion(avg), MatrixFromQuaternion(q)), 1e-12);
    // The result takes the sign of the reference (index 0).
    EXPECT_GT(avg.coeffs().dot(q.coeffs()), 0.0);
    const Eigen::Quaterniond markley = AverageQuaternionsMarkley({q, flipped}, {1.0, 1.0});
    EXPECT_LT(RotationDistance(MatrixFromQuaternion(markley), MatrixFromQuaternion(q)), 1e-12);
  }
}

TEST(QuaternionAverage, WeightedMeanOfTwoRotationsAboutOneAxis) {
  // Rotations by 0 and 0.2 rad about z, equal weights: the chordal mean is 0.1 rad exactly.
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond b(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond bf(-b.w(), -b.x(), -b.y(), -b.z());
  EXPECT_NEAR(RotationAngle(AverageQuaternions({a, bf}, {1.0, 1.0})), 0.1, 1e-14);
  // All weight on one input returns it.
  EXPECT_LT(RotationDistance(MatrixFromQuaternion(AverageQuaternions({a, b}, {0.0, 1.0})), MatrixFromQuaternion(b)),
            1e-14);
}

TEST(QuaternionAverage, BadWeightsAreErrors) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  EXPECT_THROW(AverageQuaternions({}, {}), InputError);
  EXPECT_THROW(AverageQuaternions({q}, {1.0, 2.0}), InputError);
  EXPECT_THROW(AverageQuaternions({q, q}, {0.0, 0.0}), InputError);
  EXPECT_THROW(AverageQuaternions({q}, {-1.0}), InputError);
  EXPECT_THROW(AverageQuaternions({q}, {NAN}), InputError);
}

}  // namespace
}  // namespace rrr
