// Tests of the long-sequence selections (eval/benchmark_long_sequence) and the DL3DV pose
// benchmark (dl3dv_pose in eval/benchmark_pose): which frames and sequences each length takes
// (first N at the stride, shorter sequences left out and listed), ideal predictions scoring 0 at
// every length, the point-map sweep's frame counts, the seeded DL3DV scene subset (reproducible,
// sorted, seed-dependent, all scenes when asked for all), and DL3DV's rotation RMSE on a known
// rotation perturbation.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "data_loaders/readers/reader_util.h"
#include "data_loaders/registry.h"
#include "eval/benchmark_long_sequence.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "tests/common/temp_dir.h"
#include "tests/eval/benchmark_test_fixtures.h"

namespace rrr {
namespace {

using namespace testing;  // NOLINT: the fixture writers

TEST(LongSequence, PoseLengthsTakeTheFirstFramesAndLeaveShortSequencesOut) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_sitting_static"), 13);
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 25);
  LongPoseBenchmarkOptions o = LongPoseBenchmarkPreset("tum_dynamics_pose_long");
  EXPECT_EQ(o.selection.lengths.size(), 10u);  // 100 ... 1000
  o.selection.lengths = {10, 20, 30};
  std::vector<std::string> too_short;
  const PoseBenchmarkOptions at10 = PoseOptionsAtLength(o, tmp.Sub("data"), 10, &too_short);
  EXPECT_TRUE(too_short.empty());
  EXPECT_EQ(at10.sequences.size(), 2u);
  const PoseBenchmarkOptions at20 = PoseOptionsAtLength(o, tmp.Sub("data"), 20, &too_short);
  ASSERT_EQ(at20.sequences.size(), 1u);
  EXPECT_EQ(at20.sequences[0], "rgbd_dataset_freiburg3_walking_xyz");
  ASSERT_EQ(too_short.size(), 1u);
  EXPECT_EQ(too_short[0], "rgbd_dataset_freiburg3_sitting_static");
  too_short.clear();
  EXPECT_TRUE(PoseOptionsAtLength(o, tmp.Sub("data"), 30, &too_short).sequences.empty());
  EXPECT_EQ(too_short.size(), 2u);
  // The frames of length 20: the first 20 associated frames, consecutive.
  const std::vector<PlannedSequence> plan =
      PlanBenchmarkFrames(at20.dataset, tmp.Sub("data"), at20.dataset_params, at20.sequences);
  ASSERT_EQ(plan.size(), 1u);
  ASSERT_EQ(plan[0].frames.size(), 20u);
  EXPECT_NEAR(plan[0].frames[19].timestamp, 100.0 + 19 / 30.0, 1e-9);
  // Stride 2 and keeping short sequences: 13 frames -> 7 at stride 2, all of them at length 10.
  o.selection.stride = 2;
  o.selection.skip_shorter = false;
  const PoseBenchmarkOptions kept = PoseOptionsAtLength(o, tmp.Sub("data"), 10, nullptr);
  const std::vector<PlannedSequence> p2 = PlanBenchmarkFrames(kept.dataset, tmp.Sub("data"), kept.dataset_params, kept.sequences);
  ASSERT_EQ(p2.size(), 2u);
  EXPECT_EQ(p2[0].frames.size(), 7u);
  EXPECT_EQ(p2[1].frames.size(), 10u);
  EXPECT_NEAR(p2[1].frames[1].timestamp, 100.0 + 2 / 30.0, 1e-9);
  // The written plan lists the frames in output order.
  WriteFramePlan(plan, tmp.Sub("plan"));
  const std::string text = ReadFileToString(tmp.Sub("plan/rgbd_dataset_freiburg3_walking_xyz.txt"));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 20);
  EXPECT_EQ(text.rfind("19\t", 0), std::string::npos);
  EXPECT_NE(text.find("\n19\t"), std::string::npos);
}

TEST(LongSequence, IdealPredictionsScoreZeroAtEveryLength) {
  TempDir tmp;
  WriteScanNetScene(tmp.Sub("data/scans_test/scene0707_00"), 24);
  LongPoseBenchmarkOptions o = LongPoseBenchmarkPreset("scannet_pose_long");
  o.selection.lengths = {8, 16, 32};
  LongSequenceResult sweep;
  sweep.benchmark = "scannet_pose_long";
  sweep.kind = "pose";
  for (int n : o.selection.lengths) {
    std::vector<std::string> too_short;
    const PoseBenchmarkOptions at = PoseOptionsAtLength(o, tmp.Sub("data"), n, &too_short);
    if (at.sequences.empty()) {
      LongSequenceRow row;
      row.length = n;
      row.too_short = too_short;
      sweep.rows.push_back(row);
      continue;
    }
    std::vector<Rigid3> poses;
    for (int i = 0; i < n; ++i) poses.push_back(NoisyPose(i, 0.0));
    const std::string pred = tmp.Sub("pred/n" + std::to_string(n) + "/scene0707_00");
    WritePrediction(pred, poses, true);
    const PoseBenchmarkResult r = RunPoseBenchmark("scannet_pose_long", at, tmp.Sub("data"), tmp.Sub("pred/n" + std::to_string(n)));
    ASSERT_EQ(r.sequences.size(), 1u);
    EXPECT_EQ(r.sequences[0].gt_frames, static_cast<std::size_t>(n));
    EXPECT_EQ(r.ate, 0.0);
    sweep.rows.push_back(LongRowFromPose(n, r, too_short));
  }
  WriteLongSequenceResult(sweep, tmp.Sub("out"));
  const nlohmann::json j = nlohmann::json::parse(ReadFileToString(tmp.Sub("out/results.json")));
  ASSERT_EQ(j["lengths"].size(), 3u);
  EXPECT_TRUE(j["lengths"][1]["evaluated"].get<bool>());
  EXPECT_EQ(j["lengths"][1]["ate"].get<double>(), 0.0);
  EXPECT_FALSE(j["lengths"][2]["evaluated"].get<bool>());
  EXPECT_EQ(j["lengths"][2]["too_short"][0].get<std::string>(), "scene0707_00");
  const std::string md = ReadFileToString(tmp.Sub("out/results.md"));
  EXPECT_NE(md.find("| 16 | 1 | 0.00000 | 0.00000 | 0.00000 | n/a | n/a |  |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 32 | 0 | n/a"), std::string::npos) << md;
}

TEST(LongSequence, PointmapLengthsAreConsecutiveFrames) {
  TempDir tmp;
  WriteSevenScenesSequence(tmp.Sub("data"), "chess", 1, 12, 16, 12);
  WriteSevenScenesSequence(tmp.Sub("data"), "stairs", 2, 6, 16, 12);
  LongPointmapBenchmarkOptions o = LongPointmapBenchmarkPreset("sevenscenes_pointmap_long");
  EXPECT_EQ(o.selection.lengths, (std::vector<int>{200, 500, 1000}));
  std::vector<std::string> too_short;
  const PointmapBenchmarkOptions at10 = PointmapOptionsAtLength(o, tmp.Sub("data"), 10, &too_short);
  ASSERT_EQ(at10.sequences.size(), 1u);
  EXPECT_EQ(at10.sequences[0], "chess/seq-01");
  EXPECT_EQ(too_short, (std::vector<std::string>{"stairs/seq-02"}));
  const auto plan = PlanBenchmarkFrames(at10.dataset, tmp.Sub("data"), at10.dataset_params, at10.sequences,
                                        [at10](const SequencePtr& s) { return PointmapBenchmarkFrames(s, at10); });
  ASSERT_EQ(plan[0].frames.size(), 10u);
  EXPECT_EQ(plan[0].frames[9].name, "frame-000009");
}

TEST(Dl3dvPose, SeededSceneSubsetIsReproducibleSortedAndSeedDependent) {
  TempDir tmp;
  for (const std::string scene : {"s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7"}) WriteDl3dvScene(tmp.Sub("data/" + scene), 4);
  PoseBenchmarkOptions o = PoseBenchmarkPreset("dl3dv_pose");
  EXPECT_EQ(o.sample_sequences, 25);
  EXPECT_THROW(PoseBenchmarkSequenceList(o, tmp.Sub("data")), InputError);  // only 8 scenes
  o.sample_sequences = 3;
  const std::vector<std::string> a = PoseBenchmarkSequenceList(o, tmp.Sub("data"));
  ASSERT_EQ(a.size(), 3u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(PoseBenchmarkSequenceList(o, tmp.Sub("data")), a);
  bool differs = false;
  for (int64_t seed = 1; seed < 6; ++seed) {
    o.sample_seed = seed;
    differs = differs || PoseBenchmarkSequenceList(o, tmp.Sub("data")) != a;
  }
  EXPECT_TRUE(differs);
  o.sample_sequences = 8;
  EXPECT_EQ(PoseBenchmarkSequenceList(o, tmp.Sub("data")).size(), 8u);
  // Resolving the subset into `sequences` and sampling again keeps it (the CLI resolves it once).
  o.sample_sequences = 3;
  o.sample_seed = 0;
  o.sequences = a;
  EXPECT_EQ(PoseBenchmarkSequenceList(o, tmp.Sub("data")), a);
}

TEST(Dl3dvPose, RotationRmseOfAKnownPerturbationAndIdealScores) {
  TempDir tmp;
  WriteDl3dvScene(tmp.Sub("data/a"), 6);
  WriteDl3dvScene(tmp.Sub("data/b"), 6);
  PoseBenchmarkOptions o = PoseBenchmarkPreset("dl3dv_pose");
  o.sample_sequences = 0;
  std::vector<Rigid3> ideal, turned;
  const double angle = 0.1;
  for (int i = 0; i < 6; ++i) {
    ideal.push_back(GtPose(i));
    const Eigen::Matrix3d extra = Eigen::AngleAxisd(angle, Eigen::Vector3d(0, 0, 1)).toRotationMatrix();
    turned.push_back(Rigid3(GtPose(i).rotation() * extra, GtPose(i).translation()));
  }
  WritePrediction(tmp.Sub("pred/a"), ideal, true);
  WritePrediction(tmp.Sub("pred/b"), turned, true);
  const PoseBenchmarkResult r = RunPoseBenchmark("dl3dv_pose", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.sequences.size(), 2u);
  EXPECT_NEAR(r.sequences[0].metrics.rot_deg.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.sequences[0].metrics.ate_norm_pct, 0.0, 1e-9);
  // Positions unchanged: the alignment is the identity and every rotation is off by 0.1 rad.
  EXPECT_NEAR(r.sequences[1].metrics.rot_deg.rmse, angle * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(r.sequences[1].metrics.ate.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.rot_rmse_deg, angle * 90.0 / M_PI, 1e-9);
  WritePoseBenchmarkResult(r, tmp.Sub("out"));
  const std::string md = ReadFileToString(tmp.Sub("out/results.md"));
  EXPECT_NE(md.find("ATE-norm (%)"), std::string::npos) << md;
  EXPECT_NE(md.find("| b | 6 | 0.000 | 0.0000 | 5.730 |"), std::string::npos) << md;
}

TEST(LongSequence, ConfigFilesHoldThePresets) {
  for (const std::string& name : LongPoseBenchmarkNames()) {
    LongPoseBenchmarkOptions preset = LongPoseBenchmarkPreset(name), loaded;
    LoadOptionsFile(loaded, std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/" + name + ".yaml");
    EXPECT_EQ(ToYaml(loaded), ToYaml(preset)) << name;
  }
  for (const std::string& name : LongPointmapBenchmarkNames()) {
    LongPointmapBenchmarkOptions preset = LongPointmapBenchmarkPreset(name), loaded;
    LoadOptionsFile(loaded, std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/" + name + ".yaml");
    EXPECT_EQ(ToYaml(loaded), ToYaml(preset)) << name;
  }
}

}  // namespace
}  // namespace rrr
