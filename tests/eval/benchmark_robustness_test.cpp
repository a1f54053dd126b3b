// Tests of the robustness benchmark runner (eval/benchmark_robustness) on a tiny native-format
// ETH3D fixture (three scenes, COLMAP text models): the planned streams are deterministic per
// seed, take distractors from the other scenes only and keep the calibration prefix clean; a
// decisions file that rejects all but one distractor and accepts all but one clean frame scores
// the hand count SR 1/2, CleanAccept 4/5, BFS 0.65, and so do the same decisions given as the
// keyframes.json of a reconstruct run (frame / rejection events, a skipped unreadable frame);
// inconsistent keyframes.json files are errors naming the file.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include "eval/benchmark_robustness.h"
#include "rrr/core/error.h"
#include "tests/common/temp_dir.h"
#include "tests/eval/benchmark_test_fixtures.h"

namespace rrr {
namespace {
using namespace testing;  // NOLINT: the fixture writers

RobustnessBenchmarkOptions SmallOptions() {
  RobustnessBenchmarkOptions o = RobustnessBenchmarkPreset("eth3d_robustness");
  o.num_clean = 5;
  o.num_distractors = {2};
  o.trials = 3;
  return o;
}

TEST(RobustnessBenchmark, StreamsAreSeededFromOtherScenesWithCleanPrefix) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 6);
  const RobustnessBenchmarkOptions o = SmallOptions();
  const auto a = PlanRobustnessStreams(o, tmp.Sub("data"));
  const auto b = PlanRobustnessStreams(o, tmp.Sub("data"));
  ASSERT_EQ(a.size(), 9u);  // 3 scenes x 1 setting x 3 trials
  bool trials_differ = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].frames.size(), 7u);
    EXPECT_EQ(a[k].seed, static_cast<uint64_t>(a[k].trial));
    int distractors = 0;
    for (std::size_t i = 0; i < a[k].frames.size(); ++i) {
      const PlannedFrame& f = a[k].frames[i];
      EXPECT_EQ(f.image, b[k].frames[i].image);  // deterministic
      if (i < 3) EXPECT_FALSE(f.is_distractor);
      if (f.is_distractor) {
        ++distractors;
        EXPECT_NE(f.scene, a[k].scene);
      } else {
        EXPECT_EQ(f.scene, a[k].scene);
      }
    }
    EXPECT_EQ(distractors, 2);
    if (k % 3 != 0) {
      for (std::size_t i = 0; i < 7; ++i) trials_differ |= a[k].frames[i].image != a[k - 1].frames[i].image;
    }
  }
  EXPECT_TRUE(trials_differ);
  WriteRobustnessStreams(a, tmp.Sub("out"));
  const std::string text = ReadFileToString(tmp.Sub("out/streams/courtyard/n2/trial_1.txt"));
  EXPECT_NE(text.find("clean\t" + a[1].frames[0].image + "\n"), std::string::npos);
}

TEST(RobustnessBenchmark, HandCountedDecisions) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 6);
  const RobustnessBenchmarkOptions o = SmallOptions();
  for (const PlannedStream& s : PlanRobustnessStreams(o, tmp.Sub("data"))) {
    // Accept the first distractor (a miss) and reject the last clean frame (a false alarm).
    std::string text = "# decisions\n";
    bool first_distractor = true;
    int clean_left = 5;
    for (const PlannedFrame& f : s.frames) {
      bool accept;
      if (f.is_distractor) {
        accept = first_distractor;
        first_distractor = false;
      } else {
        accept = --clean_left > 0;
      }
      text += accept ? "accept\n" : "0\n";
    }
    WriteText(tmp.Sub("pred/" + s.RelativeDir() + "/decisions.txt"), text);
  }
  const RobustnessBenchmarkResult r = RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.settings.size(), 1u);
  ASSERT_EQ(r.settings[0].scenes.size(), 3u);
  for (const FilteringScore& f : r.settings[0].per_scene) {
    EXPECT_DOUBLE_EQ(f.success_rate, 0.5);
    EXPECT_DOUBLE_EQ(f.clean_accept, 0.8);
    EXPECT_DOUBLE_EQ(f.bfs, 0.65);
    EXPECT_EQ(f.num_distractors, 6);  // 3 trials x 2
  }
  EXPECT_DOUBLE_EQ(r.settings[0].mean.bfs, 0.65);
  WriteRobustnessBenchmarkResult(r, tmp.Sub("out"));
  std::ifstream in(tmp.Sub("out/results.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["settings"][0]["bfs"].get<double>(), 0.65);
  // One decision too few is an error naming the file.
  WriteText(tmp.Sub("pred/facade/n2/trial_2/decisions.txt"), "1\n1\n1\n");
  EXPECT_THROW(RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
  WriteText(tmp.Sub("pred/facade/n2/trial_2/decisions.txt"), "maybe\n");
  EXPECT_THROW(ReadDecisions(tmp.Sub("pred/facade/n2/trial_2/decisions.txt")), InputError);
}

// The keyframes.json events of a run that accepts `accepted[i]` for stream position i; positions
// in `skipped` were unreadable (a "skipped" event, no stream id).
std::string KeyframesJson(const std::vector<bool>& accepted, const std::set<int>& skipped = {}) {
  nlohmann::json j;
  j["events"] = nlohmann::json::array();
  int id = 0, output = 0;
  for (int i = 0; i < static_cast<int>(accepted.size()); ++i) {
    if (skipped.count(i)) {
      j["events"].push_back({{"type", "skipped"}, {"source_index", i}, {"name", "x.JPG"}, {"reason", "bad"}});
      continue;
    }
    if (accepted[i]) {
      j["events"].push_back({{"frame", id}, {"type", "frame"}, {"output", output++}, {"source_index", i}});
      if (id == 0) j["events"].push_back({{"frame", id}, {"type", "admission"}, {"forced", false}});
    } else {
      j["events"].push_back({{"frame", id}, {"type", "rejection"}, {"name", "x.JPG"}, {"score", 0.1}});
    }
    ++id;
  }
  j["segments"] = nlohmann::json::array();
  j["final_keyframes"] = {0};
  return j.dump();
}

TEST(RobustnessBenchmark, KeyframesJsonOfReconstructGivesTheSameScores) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 6);
  const RobustnessBenchmarkOptions o = SmallOptions();
  for (const PlannedStream& s : PlanRobustnessStreams(o, tmp.Sub("data"))) {
    std::vector<bool> accepted;
    bool first_distractor = true;
    int clean_left = 5;
    for (const PlannedFrame& f : s.frames) {
      if (f.is_distractor) {
        accepted.push_back(first_distractor);
        first_distractor = false;
      } else {
        accepted.push_back(--clean_left > 0);
      }
    }
    // Trial 0's last frame is unreadable instead of rejected: it counts as not accepted too.
    const bool last_clean_rejected = !s.frames.back().is_distractor && !accepted.back();
    const std::set<int> skipped = s.trial == 0 && last_clean_rejected ? std::set<int>{6} : std::set<int>{};
    WriteText(tmp.Sub("pred/" + s.RelativeDir() + "/keyframes.json"), KeyframesJson(accepted, skipped));
  }
  const RobustnessBenchmarkResult r = RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.settings[0].per_scene.size(), 3u);
  for (const FilteringScore& f : r.settings[0].per_scene) {
    EXPECT_DOUBLE_EQ(f.success_rate, 0.5);
    EXPECT_DOUBLE_EQ(f.clean_accept, 0.8);
    EXPECT_DOUBLE_EQ(f.bfs, 0.65);
  }
  // decisions.txt wins over keyframes.json in the same folder.
  WriteText(tmp.Sub("pred/facade/n2/trial_2/decisions.txt"), "1\n1\n1\n1\n1\n1\n1\n");
  const RobustnessBenchmarkResult all = RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred"));
  EXPECT_GT(all.settings[0].per_scene[2].clean_accept, 0.8);
  // Inconsistent files.
  const std::string path = tmp.Sub("k/keyframes.json");
  WriteText(path, KeyframesJson({true, false, true}));
  EXPECT_EQ(ReadKeyframesDecisions(path, 3), (std::vector<bool>{true, false, true}));
  EXPECT_THROW(ReadKeyframesDecisions(path, 4), InputError);  // stream frame 3 undecided
  EXPECT_THROW(ReadKeyframesDecisions(path, 2), InputError);  // frame 2 outside the stream
  WriteText(path, KeyframesJson({true, true, true}, {1}));
  EXPECT_EQ(ReadKeyframesDecisions(path, 3), (std::vector<bool>{true, false, true}));
  WriteText(path, "{\"events\": [{\"frame\": 0, \"type\": \"frame\", \"source_index\": 5}]}");
  EXPECT_THROW(ReadKeyframesDecisions(path, 1), InputError);  // a run with another stride
  WriteText(path, "{\"segments\": []}");
  try {
    ReadKeyframesDecisions(path, 1);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keyframes.json"), std::string::npos) << e.what();
  }
  std::filesystem::remove(tmp.Sub("pred/facade/n2/trial_2/decisions.txt"));
  std::filesystem::remove(tmp.Sub("pred/facade/n2/trial_2/keyframes.json"));
  EXPECT_THROW(RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
}

TEST(RobustnessBenchmark, ConfigFilesHoldThePresets) {
  for (const std::string& name : RobustnessBenchmarkNames()) {
    RobustnessBenchmarkOptions preset = RobustnessBenchmarkPreset(name);
    RobustnessBenchmarkOptions loaded;
    LoadOptionsFile(loaded, std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/" + name + ".yaml");
    EXPECT_EQ(ToYaml(loaded), ToYaml(preset)) << name;
  }
}

}  // namespace
}  // namespace rrr
