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
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/trajectory_io.h"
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
  const std::vector<PlannedSequence> p2 =
      PlanBenchmarkFrames(kept.dataset, tmp.Sub("data"), kept.dataset_params, kept.sequences);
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
  // The hook sees each length's selection and writes the ideal (Sim(3)-moved) prediction for it.
  std::vector<int> hooked;
  const LongSequenceResult sweep = RunLongPoseSweep(
      "scannet_pose_long", o, tmp.Sub("data"), tmp.Sub("pred"), tmp.Sub("out"), [&](const LongSequenceStage& stage) {
        hooked.push_back(stage.length);
        EXPECT_EQ(stage.tag, "n" + std::to_string(stage.length));
        const auto plan = PlanBenchmarkFrames(stage.dataset, tmp.Sub("data"), stage.params, stage.sequences);
        EXPECT_EQ(plan[0].frames.size(), static_cast<std::size_t>(stage.length));
        std::vector<Rigid3> poses;
        for (int i = 0; i < stage.length; ++i) poses.push_back(NoisyPose(i, 0.0));
        WritePrediction(tmp.Sub("pred/" + stage.tag + "/scene0707_00"), poses, true);
        return true;
      });
  EXPECT_EQ(hooked, (std::vector<int>{8, 16}));  // 32 > 24 frames: no sequence, no hook
  ASSERT_EQ(sweep.rows.size(), 3u);
  EXPECT_TRUE(sweep.rows[0].evaluated);
  EXPECT_EQ(sweep.rows[0].ate, 0.0);
  EXPECT_EQ(sweep.rows[1].num_sequences, 1u);
  EXPECT_TRUE(std::filesystem::exists(tmp.Sub("out/n16/scene0707_00/gt.tum")));
  EXPECT_EQ(ReadTumTrajectory(tmp.Sub("out/n16/scene0707_00/gt.tum")).size(), 16u);
  // A hook that stops (--plan-only) leaves the rows unevaluated.
  const LongSequenceResult stopped = RunLongPoseSweep("scannet_pose_long", o, tmp.Sub("data"), tmp.Sub("pred"),
                                                      tmp.Sub("out2"), [](const LongSequenceStage&) { return false; });
  EXPECT_FALSE(stopped.rows[0].evaluated);
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("out2/n8")));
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

TEST(LongSequence, PointmapSweepScoresIdealPredictionsPerLength) {
  TempDir tmp;
  WriteSevenScenesSequence(tmp.Sub("data"), "chess", 1, 12, 40, 30);
  LongPointmapBenchmarkOptions o = LongPointmapBenchmarkPreset("sevenscenes_pointmap_long");
  o.selection.lengths = {4, 8};
  o.pointmap.crop_size = 0;
  const LongSequenceResult sweep = RunLongPointmapSweep(
      "sevenscenes_pointmap_long", o, tmp.Sub("data"), tmp.Sub("pred"), tmp.Sub("out"),
      [&](const LongSequenceStage& stage) {
        // Ideal predictions: the GT keyframes' own depth, pose and intrinsics.
        DatasetOptions d;
        d.name = stage.dataset;
        d.root = tmp.Sub("data");
        d.params = stage.params;
        const SequencePtr k = stage.select(OpenDataset(d)->OpenSequence("chess/seq-01"));
        EXPECT_EQ(k->size(), static_cast<std::size_t>(stage.length));
        const std::string dir = tmp.Sub("pred/" + stage.tag + "/chess/seq-01");
        for (std::size_t i = 0; i < k->size(); ++i) {
          const Frame f = k->LoadFrame(i);
          CreateDirectories(dir + "/depth");
          CreateDirectories(dir + "/camera");
          const cv::Mat depth = f.depth.clone();
          WriteNpy(dir + "/depth/" + ZeroPad(static_cast<long long>(i), 6) + ".npy",
                   MakeNpyFloat32({depth.rows, depth.cols}, depth.ptr<float>()));
          const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = f.world_from_cam.Matrix();
          const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> km = f.intrinsics.Matrix();
          WriteNpz(dir + "/camera/" + ZeroPad(static_cast<long long>(i), 6) + ".npz",
                   {{"pose", MakeNpyFloat64({4, 4}, m.data())}, {"intrinsics", MakeNpyFloat64({3, 3}, km.data())}});
        }
        return true;
      });
  ASSERT_EQ(sweep.rows.size(), 2u);
  for (const LongSequenceRow& row : sweep.rows) {
    ASSERT_TRUE(row.evaluated);
    EXPECT_NEAR(row.pointmap.acc, 0.0, 1e-12);
    EXPECT_NEAR(row.pointmap.comp, 0.0, 1e-12);
  }
  const nlohmann::json n8 = nlohmann::json::parse(ReadFileToString(tmp.Sub("out/n8/results.json")));
  EXPECT_EQ(n8["scenes"][0]["frames"].get<int>(), 8);
  EXPECT_EQ(n8["scenes"][0]["num_gt"].get<int>(), 8 * 40 * 30);
}

TEST(Dl3dvPose, SeededSceneSubsetIsReproducibleSortedAndSeedDependent) {
  TempDir tmp;
  for (const std::string scene : {"s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7"})
    WriteDl3dvScene(tmp.Sub("data/" + scene), 4);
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
