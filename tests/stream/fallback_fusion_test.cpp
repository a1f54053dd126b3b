// The official fallback acceptance arithmetic (rrr/stream/fallback_fusion.h) and the back-end's
// depth_ransac bridge replay: drought replays that lower the bridge scores are rejected (the
// segment and its context stay), accepted ones blend the bridge poses and set the new scale.
#include "rrr/stream/fallback_fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rrr/geometry/rotation.h"
#include "rrr/stream/stream_backend.h"
#include "tests/stream/exact_edge.h"
#include "tests/stream/retention_holder.h"

namespace rrr {
namespace {

std::vector<float> Ramp(std::size_t n, float start, float step) {
  std::vector<float> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = start + step * static_cast<float>(k % 97);
  return v;
}

TEST(DepthScaleRansac, RecoversTheScaleDespiteOutliersAndIsDeterministic) {
  const std::size_t n = 3000;
  const std::vector<float> fresh = Ramp(n, 1.0f, 0.01f);
  std::vector<float> old(n), conf(n, 2.0f);
  for (std::size_t k = 0; k < n; ++k) old[k] = 1.7f * fresh[k];
  for (std::size_t k = 0; k < n; k += 5) old[k] *= 3.0f;  // 20% outliers
  conf[1] = 1.0f;                                         // filtered by the confidence
  const std::vector<DepthScalePair> pairs = {{old.data(), fresh.data(), conf.data(), n}};
  std::mt19937_64 a(7), b(7);
  const DepthScaleEstimate ea = EstimateDepthScaleRansac(pairs, DepthScaleOptions(), a);
  const DepthScaleEstimate eb = EstimateDepthScaleRansac(pairs, DepthScaleOptions(), b);
  EXPECT_NEAR(ea.scale, 1.7, 1e-5);
  EXPECT_EQ(ea.scale, eb.scale);  // same seed, same draws
  EXPECT_EQ(ea.pixels, static_cast<int64_t>(n) - 1);
  EXPECT_EQ(ea.hypotheses, 200);
  EXPECT_EQ(ea.best_inliers, ea.pixels - static_cast<int64_t>(n / 5));
  EXPECT_FALSE(ea.independent_of_draws);

  // No outliers and a spread below exp(0.2): every hypothesis has every pixel as inlier.
  std::vector<float> clean(n);
  for (std::size_t k = 0; k < n; ++k) clean[k] = 0.9f * fresh[k] * (1.0f + 0.05f * ((k % 3) - 1.0f));
  const DepthScaleEstimate ec = EstimateDepthScaleRansac({{clean.data(), fresh.data(), nullptr, n}}, {}, a);
  EXPECT_TRUE(ec.independent_of_draws);
  EXPECT_EQ(ec.best_inliers, ec.pixels);
  double on = 0, nn = 0;
  for (std::size_t k = 0; k < n; ++k) on += double(clean[k]) * fresh[k], nn += double(fresh[k]) * fresh[k];
  EXPECT_NEAR(ec.scale, on / nn, 1e-12);

  // Too few pixels: 1.0, as the official estimator returns.
  EXPECT_EQ(EstimateDepthScaleRansac({{old.data(), fresh.data(), conf.data(), 5}}, {}, a).scale, 1.0);
  // Fewer pixels than iterations: a permutation of all of them.
  EXPECT_EQ(EstimateDepthScaleRansac({{old.data(), fresh.data(), nullptr, 50}}, {}, a).hypotheses, 50);
}

TEST(FallbackScale, ResolutionAndAcceptanceFollowTheOfficialRules) {
  EXPECT_EQ(ResolveFallbackScale(1.3, std::nullopt), 1.3);
  EXPECT_EQ(ResolveFallbackScale(1.0, 1.1), 1.1);  // 1.0 = no pose estimate
  EXPECT_EQ(ResolveFallbackScale(2.0, 1.1), 1.1);  // disagree by > 1.25x
  EXPECT_NEAR(ResolveFallbackScale(1.2, 1.1), std::sqrt(1.2 * 1.1), 1e-15);
  EXPECT_EQ(ResolveFallbackScale(-1.0, 1.1), 1.1);
  EXPECT_EQ(ResolveFallbackScale(1.2, 0.0), 1.2);

  EXPECT_TRUE(FallbackImprovesBridgeScores({0.5, 0.5, 0.5}, {100.0, 0.4, 0.5}));
  EXPECT_FALSE(FallbackImprovesBridgeScores({0.5, 0.5, 0.5}, {100.0, 0.6, 0.4}));  // last frame dropped
  EXPECT_FALSE(FallbackImprovesBridgeScores({0.5, 0.5, 0.5}, {0.1, 0.6, 0.6}));    // mean dropped
  EXPECT_FALSE(FallbackImprovesBridgeScores({}, {}));

  // Pose-distance scale: weighted median of pairwise ratios.
  const std::vector<Eigen::Vector3d> old_t = {{0, 0, 0}, {1, 0, 0}, {3, 0, 0}};
  const std::vector<Eigen::Vector3d> new_t = {{0, 0, 0}, {0.5, 0, 0}, {1.5, 0, 0}};
  EXPECT_NEAR(PoseDistanceScale(old_t, new_t, {1, 1, 1}), 2.0, 1e-12);
  EXPECT_EQ(PoseDistanceScale({old_t[0], old_t[1]}, {new_t[0], new_t[1]}, {1, 1}), 1.0);  // one pair only
}

TEST(FallbackFusion, BridgePoseAndDepthBlends) {
  const Rigid3 ref(MatrixFromAxisAngle(Eigen::Vector3d(0.1, 0.2, 0.0)), Eigen::Vector3d(1, 2, 3));
  const Rigid3 old_rel(MatrixFromAxisAngle(Eigen::Vector3d(0.0, 0.05, 0.0)), Eigen::Vector3d(0.2, 0, 0));
  const Rigid3 new_rel(MatrixFromAxisAngle(Eigen::Vector3d(0.0, 0.07, 0.0)), Eigen::Vector3d(0.1, 0, 0));
  // All weight on one side.
  const Rigid3 o = FuseBridgePose(ref, {old_rel, 1.0}, {new_rel, 1.0}, 1.0, 0.0, 2.0);
  EXPECT_LT(((old_rel * ref).Matrix() - o.Matrix()).norm(), 1e-12);
  const Rigid3 n = FuseBridgePose(ref, {old_rel, 1.0}, {new_rel, 1.0}, 0.0, 1.0, 2.0);
  EXPECT_LT(((Rigid3(new_rel.rotation(), 2.0 * new_rel.translation()) * ref).Matrix() - n.Matrix()).norm(), 1e-12);
  // Equal weights: the mean translation and the rotation halfway (about the same axis).
  const Rigid3 h = FuseBridgePose(ref, {old_rel, 1.0}, {new_rel, 1.0}, 0.5, 0.5, 1.0);
  const Rigid3 expected(MatrixFromAxisAngle(Eigen::Vector3d(0.0, 0.06, 0.0)), Eigen::Vector3d(0.15, 0, 0));
  EXPECT_LT(((expected * ref).Matrix() - h.Matrix()).norm(), 1e-12);
  // Raw quaternion norms weigh in (the official code averages the unnormalised quaternions): norm 3
  // against 1 at weights 1/4, 3/4 gives the rotation of equal weights.
  const Rigid3 raw = FuseBridgePose(ref, {old_rel, 3.0}, {new_rel, 1.0}, 0.25, 0.75, 1.0);
  EXPECT_LT((raw.rotation() - h.rotation()).norm(), 1e-12);
  EXPECT_EQ(FallbackBlendWeights(-1.0, 2.0), std::make_pair(0.0, 1.0));

  std::vector<float> d, c;
  FuseBridgeDepth({4.0f, 2.0f}, {1.0f, 3.0f}, {1.0f, 1.0f}, {3.0f, 1.0f}, 2.0, d, c);
  EXPECT_FLOAT_EQ(d[0], 0.25f * 2.0f + 0.75f * 1.0f);
  EXPECT_FLOAT_EQ(d[1], 0.75f * 1.0f + 0.25f * 1.0f);
  EXPECT_EQ(c, (std::vector<float>{4.0f, 4.0f}));
}

// A camera translating without turning: then the pose-distance scale is exact and, with the exact
// depth scale, the new segment continues the trajectory exactly.
Rigid3 GtCamFromWorld(int64_t k) { return Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.2 * k, 0.03 * k, 0)); }

PairEdge Edge(int64_t i, int64_t j, double scale, double logit) {
  return EdgeBetweenPoses(i, GtCamFromWorld(i), GtCamFromWorld(j), scale, logit);
}

StreamOptions DroughtOptions() {
  StreamOptions o = StreamPreset("official-strided");
  o.segment.max_segment_frames = 0;
  o.segment.num_bridge_frames = 3;
  o.segment.min_segment_frames = 4;
  return o;
}

// Frames 0..7 confident (logit 2), then low (logit -3) until the drought fires (3 low frames).
// `held`: a caller applying every decision.
FrameResult RunIntoDrought(StreamBackend& b, int64_t& j, RetentionHolder& held) {
  for (;; ++j) {
    std::vector<PairEdge> edges;
    for (int64_t i : b.Context()) edges.push_back(Edge(i, j, 1.0, j < 8 ? 2.0 : -3.0));
    const FrameResult r = b.PushFrame(j, {std::cos(0.3 * j), std::sin(0.3 * j)}, edges);
    held.Push(j);
    held.Apply(r.retention);
    if (r.reset != ResetReason::kNone) {
      ++j;
      return r;
    }
  }
}

std::vector<BridgeEdge> Replay(const std::vector<int64_t>& bridge, double scale, double logit) {
  std::vector<BridgeEdge> replay;
  for (std::size_t a = 0; a < bridge.size(); ++a)
    for (std::size_t c = a + 1; c < bridge.size(); ++c)
      replay.push_back({bridge[c], Edge(bridge[a], bridge[c], scale, logit)});
  return replay;
}

TEST(FallbackFusion, DroughtReplayThatLowersTheScoresIsRejected) {
  StreamBackend b(DroughtOptions());
  int64_t j = 0;
  RetentionHolder held;
  const FrameResult r = RunIntoDrought(b, j, held);
  ASSERT_EQ(r.reset, ResetReason::kDrought);
  EXPECT_EQ(b.Context(), r.bridge);
  EXPECT_TRUE(held.HoldsInputsOf(r.bridge));
  // The replay may be rejected, so the push kept what the restored context would need: the live
  // cache still holds more than the bridge.
  const std::vector<int64_t> live = held.cache;
  EXPECT_GT(live.size(), r.bridge.size());
  const BridgeReplayReport report = b.CompleteReset(Replay(r.bridge, 0.5, -4.0), 2.0);
  EXPECT_FALSE(report.accepted);
  EXPECT_LT(report.new_scores.back(), report.old_scores.back());
  // Rejected: the live cache stays, less the report's evictions, and is the restored context.
  held.Apply(report.retention);
  EXPECT_EQ(report.cache, b.Context());
  EXPECT_EQ(held.cache, b.Context());
  EXPECT_EQ(r.frame, held.cache.back());  // the drought's frame stays in the context
  EXPECT_EQ(b.segment(), r.segment);
  EXPECT_EQ(b.scale_factor(), 1.0);
  // The segment goes on: exact edges keep giving exact poses, and the caller keeps holding the context.
  std::vector<PairEdge> edges;
  for (int64_t i : b.Context()) edges.push_back(Edge(i, j, 1.0, 2.0));
  const FrameResult next = b.PushFrame(j, {1.0, 0.0}, edges);
  EXPECT_LT((next.cam_from_world.Matrix() - GtCamFromWorld(j).Matrix()).norm(), 1e-9);
  held.Push(j);
  held.Apply(next.retention);
  EXPECT_EQ(held.cache, b.Context());
  const StreamSummary s = b.Finish();
  EXPECT_EQ(s.resets, 0);
  EXPECT_EQ(s.rejected_replays, 1);
}

TEST(FallbackFusion, AcceptedReplaySetsTheScaleAndKeepsTheTrajectory) {
  StreamBackend b(DroughtOptions());
  int64_t j = 0;
  RetentionHolder held;
  const FrameResult r = RunIntoDrought(b, j, held);
  ASSERT_EQ(r.reset, ResetReason::kDrought);
  EXPECT_TRUE(held.HoldsInputsOf(r.bridge));
  const double network_scale = 0.5;  // the replayed segment's translations are half as long
  const BridgeReplayReport report = b.CompleteReset(Replay(r.bridge, network_scale, 2.0), 1.0 / network_scale);
  ASSERT_TRUE(report.accepted);
  // Accepted: the fresh cache (the bridge) replaces the live one; what the push kept for a rejection
  // goes now, cache entries and inputs alike.
  EXPECT_FALSE(report.retention.evict.empty());
  held.ReplaceCache(r.bridge);
  held.Apply(report.retention, true);
  EXPECT_EQ(held.cache, b.Context());
  EXPECT_EQ(RetentionHolder::Sorted(held.inputs), RetentionHolder::Sorted(r.bridge));
  EXPECT_NEAR(report.pose_scale, 2.0, 1e-9);
  EXPECT_NEAR(report.scale, 2.0, 1e-9);
  EXPECT_NEAR(b.scale_factor(), 2.0, 1e-9);
  EXPECT_EQ(report.new_scores.front(), 100.0);
  EXPECT_EQ(b.segment(), r.segment + 1);
  // Later frames: edges at the new network scale, composed on the blended bridge poses.
  for (int k = 0; k < 3; ++k, ++j) {
    std::vector<PairEdge> edges;
    for (int64_t i : b.Context()) edges.push_back(Edge(i, j, network_scale, 2.0));
    const FrameResult next = b.PushFrame(j, {std::cos(0.3 * j), std::sin(0.3 * j)}, edges);
    EXPECT_LT((next.cam_from_world.Matrix() - GtCamFromWorld(j).Matrix()).norm(), 1e-9) << j;
  }
}

}  // namespace
}  // namespace rrr
