// The back-end facade on exact edges: a forced (length-cap) reset and a loss-of-track reset
// with pose continuity across the bridge, scale carried through the bridge replay, KV-cache
// instructions and input validation.
#include "rrr/stream/stream_backend.h"
#include "tests/stream/exact_edge.h"
#include "tests/stream/retention_holder.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

// Ground truth: a camera moving along x while turning about y.
Rigid3 GtCamFromWorld(int64_t k) {
  const Rigid3 world_from_cam(MatrixFromAxisAngle(Eigen::Vector3d(0, 0.03 * k, 0.01 * k)),
                              Eigen::Vector3d(0.2 * k, 0.01 * k * k, 0.05 * k));
  return world_from_cam.Inverse();
}

// A token that changes with the frame, so every 3rd frame is novel at tau 0.98.
std::vector<double> GtToken(int64_t k) {
  const double a = 0.07 * k;
  return {std::cos(a), std::sin(a), 0.3};
}

PairEdge ExactEdge(int64_t i, int64_t j, double scale = 1.0, double logit = 2.0) {
  return EdgeBetweenPoses(i, GtCamFromWorld(i), GtCamFromWorld(j), scale, logit);
}

std::vector<PairEdge> EdgesFromContext(const StreamBackend& b, int64_t j, double scale = 1.0) {
  std::vector<PairEdge> edges;
  for (int64_t i : b.Context()) edges.push_back(ExactEdge(i, j, scale));
  return edges;
}

void ExpectPose(const Rigid3& actual, const Rigid3& expected, double tol = 1e-9) {
  EXPECT_LT((actual.rotation() - expected.rotation()).norm(), tol);
  EXPECT_LT((actual.translation() - expected.translation()).norm(), tol);
}

TEST(StreamBackend, ExactEdgesGiveExactPosesAndBoundedContext) {
  StreamOptions o;
  o.keyframes.max_keyframes = 4;
  StreamBackend b(o);
  for (int64_t j = 0; j < 60; ++j) {
    const FrameResult r = b.PushFrame(j, GtToken(j), EdgesFromContext(b, j));
    ASSERT_TRUE(r.accepted);
    ExpectPose(r.cam_from_world, GtCamFromWorld(j), 1e-9);
    EXPECT_LE(r.cache.size(), 5u);  // frame 1 + M_max
    EXPECT_EQ(r.cache.front(), 0);  // frame 1 is never evicted
    // The frame stays in the cache exactly when it became a keyframe.
    EXPECT_EQ(std::find(r.cache.begin(), r.cache.end(), j) != r.cache.end(), r.keyframe || j == 0);
  }
  EXPECT_LE(b.Finish().peak_context, 5);
}

// context.anchor_frames 0: a sliding window of the last recent_frames accepted frames, the first
// frame included only while it is one of them; the poses stay exact (the world frame is frame 0's).
TEST(StreamBackend, NoAnchorFramesGiveASlidingWindow) {
  StreamOptions o = StreamPreset("short-context");
  o.context.anchor_frames = 0;
  o.context.recent_frames = 3;
  o.Check();
  StreamBackend b(o);
  for (int64_t j = 0; j < 20; ++j) {
    const FrameResult r = b.PushFrame(j, GtToken(j), EdgesFromContext(b, j));
    ASSERT_TRUE(r.accepted);
    ExpectPose(r.cam_from_world, GtCamFromWorld(j), 1e-9);
    std::vector<int64_t> window;
    for (int64_t k = std::max<int64_t>(0, j - 2); k <= j; ++k) window.push_back(k);
    EXPECT_EQ(r.cache, window) << "frame " << j;
  }
  o.context.anchor_frames = -1;
  EXPECT_THROW(o.Check(), InputError);
}

TEST(StreamBackend, LengthCapResetKeepsPosesContinuousAndCarriesScale) {
  StreamOptions o;
  o.segment.max_segment_frames = 10;
  o.segment.num_bridge_frames = 3;
  StreamBackend b(o);
  RetentionHolder held;  // a caller that applies every decision
  double scale = 1.0;    // the network's scale in the current segment (drifts at every reset)
  int resets = 0;
  for (int64_t j = 0; j < 40; ++j) {
    const FrameResult r = b.PushFrame(j, GtToken(j), EdgesFromContext(b, j, scale));
    held.Push(j);
    held.Apply(r.retention);
    ASSERT_TRUE(r.accepted);
    ExpectPose(r.cam_from_world, GtCamFromWorld(j), 1e-9);
    if (r.reset != ResetReason::kNone) {
      ++resets;
      EXPECT_EQ(r.reset, ResetReason::kLengthCap);
      EXPECT_EQ(r.bridge, (std::vector<int64_t>{j - 2, j - 1, j}));  // the last 3 accepted frames
      EXPECT_EQ(r.cache, r.bridge);
      EXPECT_EQ(b.Context(), r.bridge);
      // The replay of the bridge runs at a new network scale; its edges set the scale factor.
      scale *= 0.5;
      std::vector<BridgeEdge> replay;
      for (std::size_t a = 0; a < r.bridge.size(); ++a)
        for (std::size_t c = a + 1; c < r.bridge.size(); ++c)
          replay.push_back({r.bridge[c], ExactEdge(r.bridge[a], r.bridge[c], scale)});
      EXPECT_TRUE(held.HoldsInputsOf(r.bridge)) << "frame " << j;
      const BridgeReplayReport report = b.CompleteReset(replay);
      EXPECT_NEAR(report.scale, 1.0 / scale, 1e-9);
      EXPECT_EQ(r.segment + 1, b.segment());
      held.ReplaceCache(r.bridge);
      held.Apply(report.retention, true);
    }
    // The caller holds the context's KV entries and the inputs of the frames a bridge may replay.
    EXPECT_EQ(held.cache, b.Context()) << "frame " << j;
    EXPECT_LE(held.inputs.size(), b.Context().size() + o.segment.num_bridge_frames) << "frame " << j;
  }
  // Frames 0..9 -> reset after 9 (10 frames); each later segment has 10 new frames.
  EXPECT_EQ(resets, 4);
}

TEST(StreamBackend, LossOfTrackResetBridgesOverRejectedFrames) {
  StreamOptions o;
  o.segment.num_bridge_frames = 4;
  StreamBackend b(o);
  int64_t id = 0;
  for (; id < 12; ++id) ASSERT_TRUE(b.PushFrame(id, GtToken(id), EdgesFromContext(b, id)).accepted);
  const std::vector<int64_t> before = b.Context();
  // Three off-scene frames: garbage poses with very low confidence.
  for (int k = 0; k < 3; ++k, ++id) {
    std::vector<PairEdge> edges;
    for (int64_t i : b.Context()) {
      PairEdge e = ExactEdge(i, id);
      e.target_from_reference = Rigid3(MatrixFromAxisAngle(Eigen::Vector3d(2, 1, 0)), Eigen::Vector3d(5, -3, 1));
      e.rotation_logit = e.translation_logit = -5.0;
      edges.push_back(e);
    }
    const FrameResult r = b.PushFrame(id, {0.0, 0.0, -1.0}, edges);
    EXPECT_FALSE(r.accepted);
    // Evicted in cache order, the frame itself last.
    ASSERT_FALSE(r.retention.evict.empty());
    EXPECT_EQ(r.retention.evict.back(), id);
    if (k < 2) {
      EXPECT_EQ(r.reset, ResetReason::kNone);
      EXPECT_EQ(b.Context(), before);                          // rejected frames leave the context untouched
      EXPECT_EQ(r.retention.evict, std::vector<int64_t>{id});  // and no bridge will replay them
      EXPECT_EQ(r.retention.release, std::vector<int64_t>{id});
    } else {
      EXPECT_EQ(r.reset, ResetReason::kLossOfTrack);
      EXPECT_EQ(r.bridge, (std::vector<int64_t>{8, 9, 10, 11}));  // last accepted frames
      EXPECT_EQ(b.Context(), r.bridge);
    }
  }
  // No replay edges given: the scale is carried. Clean frames continue exactly on the ground truth.
  for (; id < 30; ++id) {
    const FrameResult r = b.PushFrame(id, GtToken(id), EdgesFromContext(b, id));
    ASSERT_TRUE(r.accepted);
    EXPECT_EQ(r.segment, 1);
    ExpectPose(r.cam_from_world, GtCamFromWorld(id), 1e-9);
  }
  const StreamSummary s = b.Finish();
  EXPECT_EQ(s.rejected, 3);
  EXPECT_EQ(s.resets, 1);
}

TEST(StreamBackend, RefinementAtEndKeepsExactPoses) {
  StreamOptions o;
  o.refine_at_end = true;
  StreamBackend b(o);
  for (int64_t j = 0; j < 15; ++j) b.PushFrame(j, GtToken(j), EdgesFromContext(b, j));
  const StreamSummary s = b.Finish();
  ASSERT_TRUE(s.refined);
  ASSERT_EQ(s.refined_frames.size(), 15u);
  for (std::size_t k = 0; k < s.refined_frames.size(); ++k)
    ExpectPose(s.refined_cam_from_world[k], GtCamFromWorld(k), 1e-7);
}

TEST(StreamBackend, ResetsArePossibleOnlyWhenAnOptionCanEndASegment) {
  StreamOptions o;
  o.segment.max_segment_frames = 0;
  o.segment.drought_enabled = false;
  o.segment.reset_on_loss_of_track = true;
  o.gate.enabled = false;  // no gate, no loss of track
  EXPECT_FALSE(StreamBackend(o).ResetsPossible());
  o.gate.enabled = true;
  EXPECT_TRUE(StreamBackend(o).ResetsPossible());
  o.segment.reset_on_loss_of_track = false;
  EXPECT_FALSE(StreamBackend(o).ResetsPossible());
  o.segment.max_segment_frames = 50;
  EXPECT_TRUE(StreamBackend(o).ResetsPossible());
  o.segment.max_segment_frames = 0;
  o.segment.drought_enabled = true;
  EXPECT_TRUE(StreamBackend(o).ResetsPossible());
}

TEST(StreamBackend, ValidatesInput) {
  StreamBackend b{StreamOptions()};
  EXPECT_THROW(b.PushFrame(0, GtToken(0), {ExactEdge(5, 0)}), InputError);  // reference not in context
  b.PushFrame(0, GtToken(0), {});
  EXPECT_THROW(b.PushFrame(0, GtToken(0), {ExactEdge(0, 0)}), InputError);                   // id not increasing
  EXPECT_THROW(b.PushFrame(1, GtToken(1), {}), InputError);                                  // no edges
  EXPECT_THROW(b.PushFrame(1, GtToken(1), {ExactEdge(0, 1), ExactEdge(0, 1)}), InputError);  // duplicate
  EXPECT_THROW(b.PushFrame(1, {std::nan(""), 0, 0}, {ExactEdge(0, 1)}), InputError);
  EXPECT_THROW(b.CompleteReset({}), InputError);  // no reset pending
}

}  // namespace
}  // namespace rrr
