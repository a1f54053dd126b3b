// Presets: the YAML files in configs/stream equal the built-in presets; overrides and Check().
#include "rrr/stream/stream_options.h"

#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "tests/common/expect_error.h"

namespace rrr {
namespace {

const std::string kConfigs = std::string(RRR_TEST_DATA_DIR) + "/../../configs/stream/";

TEST(StreamPresets, YamlFilesEqualBuiltIns) {
  for (const std::string& name : StreamPresetNames()) {
    StreamOptions from_file = ResolveStreamOptions(kConfigs + name + ".yaml", {});
    StreamOptions built_in = StreamPreset(name);
    EXPECT_EQ(ToYaml(from_file), ToYaml(built_in)) << name;
  }
}

TEST(StreamPresets, PaperAndOfficialValues) {
  const StreamOptions p = StreamPreset("paper");
  EXPECT_EQ(p.keyframes.novelty_threshold, 0.98);
  EXPECT_EQ(p.keyframes.max_interval, 20);
  EXPECT_EQ(p.keyframes.max_keyframes, 100);
  EXPECT_EQ(p.gate.calibration_frames, 3);
  EXPECT_EQ(p.gate.threshold_ratio, 0.15);
  EXPECT_EQ(p.gate.max_consecutive_rejections, 3);
  EXPECT_EQ(p.keyframes.culling, KeyframeCulling::kUtility);
  const StreamOptions l = StreamPreset("official-long");
  EXPECT_EQ(l.keyframes.novelty_threshold, 0.985);
  EXPECT_EQ(l.keyframes.max_interval, 30);
  EXPECT_EQ(l.context.mode, ContextMode::kKeyframes);
  EXPECT_EQ(l.context.recent_frames, 1);
  EXPECT_EQ(l.segment.max_segment_frames, 300);
  EXPECT_TRUE(l.segment.drought_enabled);
  EXPECT_EQ(StreamPreset("official-strided").segment.max_segment_frames, 100);
  EXPECT_EQ(StreamPreset("official-test").context.mode, ContextMode::kAll);
  EXPECT_FALSE(StreamPreset("official-test").keyframes.enabled);
  // short-context: no bank, the anchor + 7 recent frames, a new segment every 30 frames joined by one
  // bridge frame with the depth scale; the rest as paper (its 5-frame bridge kept there).
  const StreamOptions s = StreamPreset("short-context");
  EXPECT_FALSE(s.keyframes.enabled);
  EXPECT_EQ(s.context.recent_frames, 7);
  EXPECT_EQ(s.segment.max_segment_frames, 30);
  EXPECT_EQ(s.segment.num_bridge_frames, 1);
  EXPECT_EQ(s.segment.scale, SegmentScale::kDepthRansac);
  EXPECT_TRUE(s.gate.enabled);
  EXPECT_EQ(p.segment.num_bridge_frames, 5);
  EXPECT_EQ(p.segment.max_segment_frames, 0);
}

TEST(StreamPresets, OverridesAndErrors) {
  const StreamOptions o = ResolveStreamOptions("paper", {"keyframes.novelty_threshold=0.9", "gate.enabled=false"});
  EXPECT_EQ(o.keyframes.novelty_threshold, 0.9);
  EXPECT_FALSE(o.gate.enabled);
  EXPECT_THROW(ResolveStreamOptions("nonsense", {}), InputError);
  EXPECT_THROW(ResolveStreamOptions("paper", {"keyframes.novelty=0.9"}), InputError);
  EXPECT_THROW(ResolveStreamOptions("paper", {"keyframes.max_keyframes=0"}), InputError);
  EXPECT_THROW(ResolveStreamOptions("paper", {"aggregation.weights=mean"}), InputError);
}

TEST(StreamPresets, ModesAreEnumsSpelledByNameWithTheChoicesInErrors) {
  const StreamOptions o = ResolveStreamOptions("paper", {"segment.scale=depth_ransac", "context.mode=all"});
  EXPECT_EQ(o.segment.scale, SegmentScale::kDepthRansac);
  EXPECT_EQ(o.context.mode, ContextMode::kAll);
  StreamOptions copy = o;
  const std::string yaml = ToYaml(copy);
  EXPECT_NE(yaml.find("scale: depth_ransac"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("mode: all"), std::string::npos) << yaml;
  testing::ExpectInputErrorMentions([] { ResolveStreamOptions("paper", {"segment.scale=metric"}); },
                                    {"--set", "segment.scale", "'metric'", "bridge, carry, depth_ransac"},
                                    "an unknown mode");
  StreamOptions from_yaml;
  testing::ExpectInputErrorMentions(
      [&] { ApplyYamlText(VisitOf(from_yaml), "gate:\n  score: median\n", "my_preset.yaml"); },
      {"my_preset.yaml", "gate.score", "mean_confidence, softplus_mean_logit"}, "an unknown mode in a file");
}

}  // namespace
}  // namespace rrr
