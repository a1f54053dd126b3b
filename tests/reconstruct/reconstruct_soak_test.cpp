// tests/reconstruct/reconstruct_soak_test: the short version of the soak benchmark
// (tests/bench/reconstruct_soak_bench.cpp, docs/reliability.md): 1,200 frames through the
// reconstructor with every output on and the paper preset. The context never exceeds the anchor
// plus the bank's M_max = 100 frames, and resident memory at the end is within 10 % of frame 300's
// (a per-frame leak of 30 KB, the size of one frame's outputs, would exceed that).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rrr/reconstruct/reconstruct_run.h"
#include "tests/common/drifting_clip.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

TEST(ReconstructSoak, TwelveHundredFramesKeepContextAndMemoryBounded) {
  testing::TempDir dir("rrr_soak_test");
  testing::WriteDriftingClip(dir.Sub("clip.safetensors"), 1200, 42, 56);
  ReconstructRunOptions o;
  o.input = dir.Sub("clip.safetensors");
  o.checkpoint = std::string(RRR_TEST_DATA_DIR) + "/parity/r3_tiny_a/weights.safetensors";
  o.model_config = std::string(RRR_TEST_DATA_DIR) + "/parity/r3_tiny_a/model.json";
  o.out_dir = dir.Sub("run");
  o.preset = "paper";
  ResolveReconstructOptions(o, {"output.progress=false", "output.stats_every=100"});
  const ReconstructRunReport report = RunReconstruction(o);
  ASSERT_EQ(report.frames, 1200);
  std::ifstream in(dir.Sub("run/run_stats.jsonl"));
  nlohmann::json at300, last;
  int samples = 0;
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json s = nlohmann::json::parse(line);
    EXPECT_LE(s["context_frames"].get<int>(), 1 + 100) << "frame " << s["frames"];
    if (s["frames"] == 300) at300 = s;
    last = s;
    ++samples;
  }
  ASSERT_EQ(samples, 12);
  ASSERT_FALSE(at300.is_null());
  EXPECT_LE(last["resident_mb"].get<double>(), 1.10 * at300["resident_mb"].get<double>())
      << "at 300: " << at300.dump() << "\nat 1200: " << last.dump();
  EXPECT_GT(last["context_frames"].get<int>(), at300["context_frames"].get<int>());  // the bank did fill up
  RecordProperty("latency_ratio_1200_over_300",
                 std::to_string(last["mean_latency_ms"].get<double>() / at300["mean_latency_ms"].get<double>()));
}

}  // namespace
}  // namespace rrr
