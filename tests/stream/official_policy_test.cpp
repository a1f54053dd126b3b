// The official streaming runs (tests/data/stream/r3_tiny_a_streaming_run.json, recorded with the
// official R^3 code) expressed with our policy: with tokens that reproduce the runs' novelty
// decisions (frames 0, 3, 6, 8 novel), the official-* presets evaluate the same edges at every
// step, hold the same KV cache and end with the same keyframe registry.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "rrr/stream/stream_backend.h"

namespace rrr {
namespace {

nlohmann::json LoadRuns() {
  std::ifstream in(std::string(RRR_TEST_DATA_DIR) + "/stream/r3_tiny_a_streaming_run.json");
  return nlohmann::json::parse(in);
}

// Orthogonal tokens per group: {0,1,2}, {3,4,5}, {6,7}, {8,9}.
std::vector<double> Token(int64_t k) {
  std::vector<double> t(4, 0.0);
  t[k < 3 ? 0 : k < 6 ? 1 : k < 8 ? 2 : 3] = 1.0;
  return t;
}

void CheckRun(const nlohmann::json& run, StreamOptions options) {
  StreamBackend b(options);
  const auto& per_step = run["per_step"];
  const auto& evaluated = run["rel_pose_frame_ids_per_step"];
  for (int64_t j = 0; j < 10; ++j) {
    std::vector<PairEdge> edges;
    for (int64_t i : b.Context()) {
      PairEdge e;
      e.reference = i;
      e.rotation_logit = e.translation_logit = 0.5;
      edges.push_back(e);
    }
    if (j > 0) {
      std::vector<int64_t> ids = b.Context();
      ids.push_back(j);
      EXPECT_EQ(ids, evaluated[j - 1].get<std::vector<int64_t>>()) << "step " << j;
    }
    const FrameResult r = b.PushFrame(j, Token(j), edges);
    EXPECT_TRUE(r.accepted);
    // The recorded cache is the state before any fallback of that step.
    if (r.reset == ResetReason::kNone) {
      EXPECT_EQ(r.cache, per_step[j]["cache_frame_ids"].get<std::vector<int64_t>>()) << "step " << j;
    } else {
      EXPECT_EQ(r.reset, ResetReason::kLengthCap);
      const auto& event = run["fallback_events"][0];
      EXPECT_EQ(event["at_frame"].get<int64_t>(), j);
      EXPECT_EQ(r.bridge, event["bridge"].get<std::vector<int64_t>>());
    }
  }
  EXPECT_EQ(b.KeyframeIds(), run["keyframe_ids"].get<std::vector<int64_t>>());
}

TEST(OfficialPolicy, TestRunAllFrames) { CheckRun(LoadRuns()["test"], StreamPreset("official-test")); }

TEST(OfficialPolicy, LocalRunDynamicCache) { CheckRun(LoadRuns()["local"], StreamPreset("official-local")); }

TEST(OfficialPolicy, FallbackSmallForcedReset) {
  // Strided-like (all-KV + fallback) with the run's small segment settings.
  StreamOptions o = ResolveStreamOptions(
      "official-strided",
      {"segment.max_segment_frames=6", "segment.num_bridge_frames=3", "segment.min_segment_frames=4"});
  CheckRun(LoadRuns()["fallback_small"], o);
}

}  // namespace
}  // namespace rrr
