// Segment ends: drought detection (threshold from the warmup mean, minimum segment length,
// cooldown), the length cap, loss of track, and the bridge selection.
#include "rrr/stream/segment_manager.h"

#include <gtest/gtest.h>

namespace rrr {
namespace {

SegmentOptions DroughtOptions() {
  SegmentOptions o = StreamPreset("official-long").segment;  // drought 3 x < 45% of a 5-frame warmup, min 16
  o.max_segment_frames = 0;
  return o;
}

TEST(SegmentManager, DroughtAfterMinimumLengthThenCooldown) {
  SegmentManager m(DroughtOptions());
  EXPECT_EQ(m.AfterFrame(true, false, 100.0, false), ResetReason::kNone);  // anchor: not scored
  for (int k = 1; k <= 15; ++k) EXPECT_EQ(m.AfterFrame(true, true, 1.0, false), ResetReason::kNone);
  EXPECT_EQ(m.AfterFrame(true, true, 0.44, false), ResetReason::kNone);  // below 0.45 = 45% of 1.0
  EXPECT_EQ(m.AfterFrame(true, true, 0.44, false), ResetReason::kNone);
  EXPECT_EQ(m.AfterFrame(true, true, 0.44, false), ResetReason::kDrought);  // third in a row, 19 frames
  // Cooldown of bridge + drought_length = 13 scored frames before the next attempt.
  for (int k = 0; k < 12; ++k) EXPECT_EQ(m.AfterFrame(true, true, 0.1, false), ResetReason::kNone) << k;
  EXPECT_EQ(m.AfterFrame(true, true, 0.1, false), ResetReason::kDrought);
}

TEST(SegmentManager, NoDroughtInShortSegmentsOrAtThreshold) {
  SegmentManager m(DroughtOptions());
  m.AfterFrame(true, false, 100.0, false);
  for (int k = 1; k <= 5; ++k) m.AfterFrame(true, true, 1.0, false);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(m.AfterFrame(true, true, 0.1, false), ResetReason::kNone);  // < 16 frames
  SegmentManager n(DroughtOptions());
  n.AfterFrame(true, false, 100.0, false);
  for (int k = 1; k <= 20; ++k) n.AfterFrame(true, true, 1.0, false);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(n.AfterFrame(true, true, 0.45, false), ResetReason::kNone);  // not below
}

TEST(SegmentManager, LengthCapAndLossOfTrack) {
  SegmentOptions o;
  o.max_segment_frames = 6;
  o.num_bridge_frames = 3;
  SegmentManager m(o);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(m.AfterFrame(true, k > 0, 1.0, false), ResetReason::kNone);
  EXPECT_EQ(m.AfterFrame(true, true, 1.0, false), ResetReason::kLengthCap);  // 6th frame of the segment
  m.BeginSegment();
  EXPECT_EQ(m.segment(), 1);
  EXPECT_EQ(m.frames_in_segment(), 0);
  EXPECT_EQ(m.AfterFrame(false, true, 0.0, true), ResetReason::kLossOfTrack);
  o.reset_on_loss_of_track = false;
  SegmentManager quiet(o);
  EXPECT_EQ(quiet.AfterFrame(false, true, 0.0, true), ResetReason::kNone);
}

TEST(SegmentManager, BridgeFromRecentFramesOrCacheOrder) {
  SegmentOptions o;
  o.num_bridge_frames = 3;
  const std::vector<int64_t> recent = {7, 8, 9, 10, 11}, cache = {0, 4, 8, 11};
  EXPECT_EQ(SegmentManager(o).SelectBridge(recent, cache), (std::vector<int64_t>{9, 10, 11}));
  o.bridge_source = BridgeSource::kCache;
  EXPECT_EQ(SegmentManager(o).SelectBridge(recent, cache), (std::vector<int64_t>{4, 8, 11}));
  o.num_bridge_frames = 10;
  EXPECT_EQ(SegmentManager(o).SelectBridge(recent, cache), cache);
}

}  // namespace
}  // namespace rrr
