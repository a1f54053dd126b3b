// Exact expectations for composition, fusion weights, top-K selection and sign alignment.
#include "rrr/stream/pose_aggregation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

Eigen::Matrix3d Rz(double degrees) { return MatrixFromAxisAngle(Eigen::Vector3d(0, 0, RadiansFromDegrees(degrees))); }

PoseCandidate Candidate(const Rigid3& ref_cam_from_world, const Rigid3& edge, double lr, double lt, int64_t id = 0) {
  PoseCandidate c;
  c.edge.reference = id;
  c.edge.target_from_reference = edge;
  c.edge.rotation_logit = lr;
  c.edge.translation_logit = lt;
  c.reference_cam_from_world = ref_cam_from_world;
  return c;
}

TEST(Composition, TargetFromReferenceTimesReference) {
  // cam_i_from_world = [I | (1,0,0)], edge = [Rz(90) | (0,1,0)]: cam_j_from_world = [Rz | Rz (1,0,0) + (0,1,0)].
  const PoseCandidate c = Candidate(Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0)),
                                    Rigid3(Rz(90), Eigen::Vector3d(0, 1, 0)), 0, 0);
  const Rigid3 p = ComposeCandidate(c, 1.0);
  EXPECT_LT((p.rotation() - Rz(90)).norm(), 1e-15);
  EXPECT_LT((p.translation() - Eigen::Vector3d(0, 2, 0)).norm(), 1e-15);
  // The segment scale multiplies the edge translation only: Rz (1,0,0) + 3 (0,1,0) = (0,4,0).
  EXPECT_LT((ComposeCandidate(c, 3.0).translation() - Eigen::Vector3d(0, 4, 0)).norm(), 1e-15);
}

TEST(Fusion, SeparateSoftmaxWeightsOfConfidences) {
  // Two references at the identity proposing camera centres (0,0,0) and (2,0,0) with the same
  // rotation: the fused centre is 2 * w_T[1], w_T = softmax(softplus(l_T)).
  const Rigid3 id;
  const PoseCandidate a = Candidate(id, Rigid3(), 3.0, 1.0);
  const PoseCandidate b = Candidate(id, Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-2, 0, 0)), -1.0, 2.0);
  AggregationOptions o;
  const AggregatedPose f = AggregatePose({a, b}, 1.0, o);
  const double sa = std::log1p(std::exp(1.0)), sb = std::log1p(std::exp(2.0));
  const double wt = std::exp(sb) / (std::exp(sa) + std::exp(sb));
  const double ra = std::log1p(std::exp(3.0)), rb = std::log1p(std::exp(-1.0));
  const double wr = std::exp(rb) / (std::exp(ra) + std::exp(rb));
  ASSERT_EQ(f.kept.size(), 2u);
  EXPECT_NEAR(f.translation_weights[1], wt, 1e-15);
  EXPECT_NEAR(f.rotation_weights[1], wr, 1e-15);
  const Eigen::Vector3d centre = -f.cam_from_world.rotation().transpose() * f.cam_from_world.translation();
  EXPECT_NEAR(centre.x(), 2.0 * wt, 1e-14);
  EXPECT_NEAR(centre.y(), 0.0, 1e-15);
  // Official weights are the softmax of the raw logits.
  o.weights = FusionWeights::kSoftmaxLogit;
  const AggregatedPose g = AggregatePose({a, b}, 1.0, o);
  EXPECT_NEAR(g.translation_weights[1], std::exp(2.0) / (std::exp(1.0) + std::exp(2.0)), 1e-15);
  EXPECT_NEAR(g.rotation_weights[1], std::exp(-1.0) / (std::exp(3.0) + std::exp(-1.0)), 1e-15);
}

TEST(Fusion, RotationIsTheNormalisedWeightedQuaternionSum) {
  // Rotations about z by 0 and 90 degrees, equal weights: the normalised sum of (1,0,0,0) and
  // (cos45, 0, 0, sin45) is the rotation by 45 degrees.
  const Rigid3 id;
  const AggregatedPose f =
      AggregatePose({Candidate(id, Rigid3(), 1, 1), Candidate(id, Rigid3(Rz(90), Eigen::Vector3d::Zero()), 1, 1)}, 1.0,
                    AggregationOptions());
  EXPECT_LT(RotationDistance(f.cam_from_world.rotation(), Rz(45)), 1e-12);
}

TEST(Fusion, QuaternionsAreSignAligned) {
  // -89 and -91 degrees about z fall on two branches of the matrix -> quaternion rule, whose
  // canonical quaternions (w > 0 resp. z > 0) have a negative dot product; summed without sign
  // alignment they nearly cancel. Aligned, the mean is the rotation by -90 degrees.
  const Rigid3 id;
  const Rigid3 a(Rz(-89), Eigen::Vector3d::Zero()), b(Rz(-91), Eigen::Vector3d::Zero());
  ASSERT_LT(a.quaternion().coeffs().dot(b.quaternion().coeffs()), 0.0);
  const AggregatedPose f = AggregatePose({Candidate(id, a, 1, 1), Candidate(id, b, 1, 1)}, 1.0, AggregationOptions());
  EXPECT_LT(RotationDistance(f.cam_from_world.rotation(), Rz(-90)), 1e-12);
}

TEST(TopK, RanksByAveragedConfidenceOrLogit) {
  const Rigid3 id;
  // A: (10, -10): mean logit 0, mean confidence ~5.0. B: (1, 1): mean logit 1, confidence 1.313.
  // C: (-3, -3): last either way. D: (0.5, 0.5): mean logit 0.5, confidence 0.974.
  const std::vector<PoseCandidate> c = {Candidate(id, id, 10, -10), Candidate(id, id, 1, 1), Candidate(id, id, -3, -3),
                                        Candidate(id, id, 0.5, 0.5)};
  AggregationOptions o;
  o.top_k = 2;
  EXPECT_EQ(SelectTopK(c, o), (std::vector<std::size_t>{0, 1}));
  o.rank_by = ReferenceRanking::kLogit;
  EXPECT_EQ(SelectTopK(c, o), (std::vector<std::size_t>{1, 3}));
  o.top_k = 10;
  EXPECT_EQ(SelectTopK(c, o), (std::vector<std::size_t>{0, 1, 2, 3}));
  // Only kept candidates are fused: with K = 1 the pose is the best candidate's.
  o.top_k = 1;
  o.rank_by = ReferenceRanking::kConfidence;
  const std::vector<PoseCandidate> d = {Candidate(id, Rigid3(Rz(10), Eigen::Vector3d(1, 2, 3)), 0, 0),
                                        Candidate(id, Rigid3(Rz(50), Eigen::Vector3d(4, 5, 6)), 4, 4)};
  const AggregatedPose f = AggregatePose(d, 1.0, o);
  EXPECT_EQ(f.kept, (std::vector<std::size_t>{1}));
  EXPECT_LT((f.cam_from_world.translation() - Eigen::Vector3d(4, 5, 6)).norm(), 1e-12);
  EXPECT_LT(RotationDistance(f.cam_from_world.rotation(), Rz(50)), 1e-12);
}

TEST(Fusion, RejectsEmptyAndNonFinite) {
  EXPECT_THROW(AggregatePose({}, 1.0, AggregationOptions()), InputError);
  const Rigid3 id;
  EXPECT_THROW(AggregatePose({Candidate(id, id, std::nan(""), 0)}, 1.0, AggregationOptions()), InputError);
}

}  // namespace
}  // namespace rrr
