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
#include <map>
#include <set>

#include "eval/benchmark_robustness.h"
#include "rrr/core/error.h"
#include "rrr/stream/outlier_gate.h"
#include "rrr/stream/stream_options.h"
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
      if (static_cast<int>(i) < o.calibration_prefix) {
        EXPECT_FALSE(f.is_distractor);
      }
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

// The paper's gate calibrates its baseline on the first N_cal scored frames, stream frames 1..3
// (frame 0 has no reference). With the benchmark's default clean prefix, every distractor -- also
// one drawn right after the prefix -- reaches a calibrated gate that can reject it. (With a prefix
// of 3, a distractor at stream frame 3 entered the baseline and was accepted.)
TEST(RobustnessBenchmark, EveryDistractorMeetsACalibratedGate) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 15);
  const RobustnessBenchmarkOptions o = RobustnessBenchmarkPreset("eth3d_robustness");
  const GateOptions gate = StreamPreset("paper").gate;
  ASSERT_TRUE(gate.enabled);
  EXPECT_EQ(o.calibration_prefix, GateCalibrationStreamFrames(gate));
  int right_after_prefix = 0, distractors = 0;
  for (const PlannedStream& s : PlanRobustnessStreams(o, tmp.Sub("data"))) {
    // A clean frame scores 1, a distractor 0.01 (far below tau_out = 0.15 of any clean baseline).
    OutlierGate g(gate);
    for (std::size_t i = 1; i < s.frames.size(); ++i) {
      const GateVerdict v = g.Evaluate(s.frames[i].is_distractor ? 0.01 : 1.0);
      if (!s.frames[i].is_distractor) continue;
      ++distractors;
      right_after_prefix += static_cast<int>(i) == o.calibration_prefix;
      EXPECT_FALSE(v.calibrating) << s.RelativeDir() << " frame " << i;
      EXPECT_TRUE(v.rejected) << s.RelativeDir() << " frame " << i;
    }
  }
  EXPECT_EQ(distractors, 3 * 10 * (5 + 14 + 30));
  EXPECT_GT(right_after_prefix, 0);  // the case the old prefix got wrong is drawn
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

// camera/NNNNNN.npz of one pose (float64).
void WriteCameraPose(const std::string& dir, std::size_t index, const Rigid3& pose) {
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = pose.Matrix();
  std::map<std::string, NpyArray> arrays;
  arrays["pose"] = MakeNpyFloat64({4, 4}, m.data());
  CreateDirectories(dir + "/camera");
  WriteNpz(dir + "/camera/" + ZeroPad(static_cast<long long>(index), 6) + ".npz", arrays);
}

// The ATE column: Sim(3)-aligned over the accepted clean frames only. Every clean pose is the ground
// truth moved by one similarity (ATE 0 after alignment); an accepted distractor carries a pose far
// away, which would show in the ATE if it were counted; so would a clean frame placed at the wrong
// stream position.
TEST(RobustnessBenchmark, AteOnTheAcceptedCleanFrames) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 8);
  RobustnessBenchmarkOptions o = RobustnessBenchmarkPreset("eth3d_robustness");
  o.num_clean = 6;
  o.num_distractors = {2};
  o.trials = 2;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  auto moved = [&](const Rigid3& gt) {
    return Rigid3(rotation * gt.rotation(), 2.5 * (rotation * gt.translation()) + Eigen::Vector3d(1, -2, 0.5));
  };
  for (const PlannedStream& s : PlanRobustnessStreams(o, tmp.Sub("data"))) {
    const std::string dir = tmp.Sub("pred/" + s.RelativeDir());
    std::vector<bool> accepted;
    for (const PlannedFrame& f : s.frames) accepted.push_back(!f.is_distractor || s.trial == 1);
    const bool as_decisions = s.scene == "facade";  // the layout of other methods: decisions.txt
    std::string decisions;
    std::size_t output = 0;
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      decisions += accepted[i] ? "1\n" : "0\n";
      if (!accepted[i]) continue;
      ASSERT_TRUE(s.frames[i].is_distractor || s.frames[i].has_pose);
      const Rigid3 pose = s.frames[i].is_distractor ? Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(100, 0, 0))
                                                    : moved(s.frames[i].world_from_cam);
      WriteCameraPose(dir, as_decisions ? i : output++, pose);
    }
    if (as_decisions) {
      WriteText(dir + "/decisions.txt", decisions);
    } else {
      WriteText(dir + "/keyframes.json", KeyframesJson(accepted));
    }
  }
  const RobustnessBenchmarkResult r = RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred"));
  const RobustnessSetting& setting = r.settings[0];
  ASSERT_EQ(setting.per_scene_ate.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_LT(setting.per_scene_ate[k], 1e-9) << setting.scenes[k];
    EXPECT_EQ(setting.per_scene_ate_trials[k], 2);
  }
  EXPECT_LT(setting.mean_ate, 1e-9);
  EXPECT_LT(setting.per_scene[0].success_rate, 1.0);  // trial 1 accepted distractors: they are in the SR, not the ATE
  // Poses 1 m off on one clean frame of one trial raise that scene's ATE (the mean over its 2 trials).
  const PlannedStream first = PlanRobustnessStreams(o, tmp.Sub("data"))[0];
  Rigid3 off = moved(first.frames[1].world_from_cam);
  off = Rigid3(off.rotation(), off.translation() + Eigen::Vector3d(0, 0, 1));
  WriteCameraPose(tmp.Sub("pred/" + first.RelativeDir()), 1, off);
  const RobustnessBenchmarkResult worse =
      RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred"));
  EXPECT_GT(worse.settings[0].per_scene_ate[0], 0.01);
  WriteRobustnessBenchmarkResult(worse, tmp.Sub("out"));
  const std::string md = ReadFileToString(tmp.Sub("out/results.md"));
  EXPECT_NE(md.find("ATE N_n=2"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(ReadFileToString(tmp.Sub("out/results.json")));
  EXPECT_DOUBLE_EQ(j["settings"][0]["scenes"][0]["ate"].get<double>(), worse.settings[0].per_scene_ate[0]);
  // A folder without camera poses scores SR / BFS and leaves the ATE out.
  std::filesystem::remove_all(tmp.Sub("pred/courtyard/n2/trial_0/camera"));
  const TrialPoseError none =
      EvaluateTrialPoses(first.frames, std::vector<bool>(first.frames.size(), true),
                         ReadTrialPoses(tmp.Sub("pred/courtyard/n2/trial_0"), first.frames.size()));
  EXPECT_FALSE(none.evaluated);
  EXPECT_EQ(RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred"))
                .settings[0]
                .per_scene_ate_trials[0],
            1);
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
