#include "rrr/geometry/alignment.h"

#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "test_util.h"

namespace rrr {
namespace {

TEST(Umeyama, RecoversARandomSim3To1e12) {
  std::mt19937_64 rng(10);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Eigen::Vector3d> source, target;
    const Sim3 truth(std::exp(testing::RandomVector(rng).x()), testing::RandomQuaternion(rng).toRotationMatrix(),
                     testing::RandomVector(rng, 5.0));
    for (int i = 0; i < 100; ++i) {
      source.push_back(testing::RandomVector(rng, 2.0));
      target.push_back(truth * source.back());
    }
    const Sim3 fit = UmeyamaAlignment(source, target, true);
    EXPECT_NEAR(fit.scale() / truth.scale(), 1.0, 1e-12);
    EXPECT_LT((fit.rotation() - truth.rotation()).norm(), 1e-12);
    EXPECT_LT((fit.translation() - truth.translation()).norm(), 1e-12 * (1 + truth.translation().norm()));
  }
}

TEST(Umeyama, RigidModeKeepsUnitScale) {
  std::mt19937_64 rng(11);
  std::vector<Eigen::Vector3d> source, target;
  const Sim3 truth(1.0, testing::RandomQuaternion(rng).toRotationMatrix(), testing::RandomVector(rng));
  for (int i = 0; i < 20; ++i) {
    source.push_back(testing::RandomVector(rng));
    target.push_back(truth * source.back());
  }
  const Sim3 fit = UmeyamaAlignment(source, target, false);
  EXPECT_EQ(fit.scale(), 1.0);
  EXPECT_LT((fit.rotation() - truth.rotation()).norm(), 1e-12);
}

TEST(Umeyama, ReflectionIsNeverReturned) {
  // A mirrored target: the best proper rotation, not a reflection.
  std::mt19937_64 rng(12);
  std::vector<Eigen::Vector3d> source, target;
  for (int i = 0; i < 30; ++i) {
    source.push_back(testing::RandomVector(rng));
    target.push_back(Eigen::Vector3d(source.back().x(), source.back().y(), -source.back().z()));
  }
  EXPECT_NEAR(UmeyamaAlignment(source, target, true).rotation().determinant(), 1.0, 1e-12);
}

TEST(Umeyama, DegenerateInputIsAnError) {
  const std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(UmeyamaAlignment(same, same, true), InputError);
  const std::vector<Eigen::Vector3d> one = {Eigen::Vector3d(1, 2, 3)};
  EXPECT_THROW(UmeyamaAlignment(one, one, true), InputError);
  std::vector<Eigen::Vector3d> a = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  std::vector<Eigen::Vector3d> b = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(UmeyamaAlignment(a, b, true), InputError);
  a.push_back(Eigen::Vector3d(NAN, 0, 0));
  b = a;
  EXPECT_THROW(UmeyamaAlignment(a, b, true), InputError);
}

TEST(AlignmentMode, Parses) {
  EXPECT_STREQ(AlignmentModeName(AlignmentMode::kSim3), "sim3");
  EXPECT_STREQ(AlignmentModeName(AlignmentMode::kSE3), "se3");
  EXPECT_STREQ(AlignmentModeName(AlignmentMode::kNone), "none");
  EXPECT_EQ(AlignmentModeNames().size(), 3u);
}

}  // namespace
}  // namespace rrr
