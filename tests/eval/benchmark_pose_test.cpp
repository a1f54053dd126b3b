// Tests of the pose benchmark runner (eval/benchmark_pose): tiny TUM, ScanNet and Sintel fixtures
// in their native formats, predictions in the per-frame layout (camera/NNNNNN.npz), and checks
// that ideal predictions score 0, a Sim(3)-moved copy scores 0, a known offset scores its length
// with alignment off, and every per-sequence value equals what `rrr eval-traj` computes
// (ReadTumTrajectory + EvaluateTrajectory) on the gt.tum / est.tum files the runner writes.
#include <cmath>
#include <cstdio>
#include <tuple>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <Eigen/Geometry>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "eval/benchmark_pose.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npz.h"
#include "rrr/io/text_format.h"
#include "rrr/io/trajectory_io.h"
#include "tests/common/temp_dir.h"
#include "tests/eval/benchmark_test_fixtures.h"

namespace rrr {
namespace {

using namespace testing;  // NOLINT: the fixture writers

// Checks each evaluated sequence against eval-traj's computation on the written files.
void ExpectEqualsEvalTraj(const PoseBenchmarkResult& r, const std::string& out) {
  double sum = 0;
  for (const PoseSequenceResult& s : r.sequences) {
    ASSERT_TRUE(s.evaluated) << s.skip_reason;
    const Trajectory gt = ReadTumTrajectory(out + "/" + s.name + "/gt.tum");
    const Trajectory est = ReadTumTrajectory(out + "/" + s.name + "/est.tum");
    const TrajectoryMetrics m = EvaluateTrajectory(gt, est, TrajectoryMetricsOptions{});  // eval-traj defaults
    EXPECT_NEAR(s.metrics.ate.rmse, m.ate.rmse, 1e-12 * (1 + m.ate.rmse)) << s.name;
    EXPECT_NEAR(s.metrics.rpe_trans.rmse, m.rpe_trans.rmse, 1e-12 * (1 + m.rpe_trans.rmse));
    EXPECT_NEAR(s.metrics.rpe_rot_deg.rmse, m.rpe_rot_deg.rmse, 1e-10 * (1 + m.rpe_rot_deg.rmse));
    EXPECT_EQ(s.ate, RoundTo6Decimals(s.metrics.ate.rmse));
    EXPECT_EQ(s.metrics.num_poses, s.gt_frames);
    sum += s.ate;
  }
  EXPECT_DOUBLE_EQ(r.ate, sum / r.sequences.size());
  std::ifstream in(out + "/results.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["ate"].get<double>(), r.ate);
  EXPECT_EQ(j["sequences"].size(), r.sequences.size());
}

TEST(PoseBenchmark, RoundingIsPythonFixed6) {
  EXPECT_EQ(RoundTo6Decimals(1.2345678), 1.234568);
  EXPECT_EQ(RoundTo6Decimals(0.0000004), 0.0);
  EXPECT_EQ(RoundTo6Decimals(0.0123454999), 0.012345);
}

TEST(PoseBenchmark, TumIdealAndSim3MovedPredictionsScoreZero) {
  testing::TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 14);  // subset: 0,3,6,9,12
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_sitting_static"), 14);
  std::vector<Rigid3> ideal, moved;
  for (int f = 0; f <= 12; f += 3) {
    ideal.push_back(GtPose(f));
    moved.push_back(NoisyPose(f, 0.0));
  }
  WritePrediction(tmp.Sub("pred/rgbd_dataset_freiburg3_walking_xyz"), ideal, true);
  WritePrediction(tmp.Sub("pred/rgbd_dataset_freiburg3_sitting_static"), moved, true);
  const PoseBenchmarkResult r =
      RunPoseBenchmark("tum_dynamics_pose", PoseBenchmarkPreset("tum_dynamics_pose"), tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.sequences.size(), 2u);
  EXPECT_EQ(r.num_evaluated, 2u);
  for (const auto& s : r.sequences) {
    EXPECT_EQ(s.gt_frames, 5u);
    EXPECT_EQ(s.ate, 0.0);
    EXPECT_EQ(s.rpe_trans, 0.0);
    EXPECT_EQ(s.rpe_rot_deg, 0.0);
  }
  EXPECT_EQ(r.ate, 0.0);
  ASSERT_EQ(r.sequences[0].name, "rgbd_dataset_freiburg3_sitting_static");  // sorted
  EXPECT_NEAR(r.sequences[0].metrics.alignment.scale(), 1 / 2.5, 1e-9);     // the moved copy, pred -> GT
  EXPECT_NEAR(r.sequences[1].metrics.alignment.scale(), 1.0, 1e-9);
  // The GT timestamps (real TUM stamps) were given to the prediction.
  EXPECT_EQ(r.sequences[0].estimate.timestamps, r.sequences[0].ground_truth.timestamps);
  EXPECT_GT(r.sequences[0].estimate.timestamps[1], 100.0);
}

TEST(PoseBenchmark, KnownOffsetWithoutAlignmentScoresItsLength) {
  testing::TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 9);
  std::vector<Rigid3> shifted;
  for (int f = 0; f <= 6; f += 3) {
    Rigid3 p = GtPose(f);
    p.translation() += Eigen::Vector3d(0.3, 0.4, 0.0);  // world translation by 0.5
    shifted.push_back(p);
  }
  WritePrediction(tmp.Sub("pred/rgbd_dataset_freiburg3_walking_xyz"), shifted, true);
  PoseBenchmarkOptions o = PoseBenchmarkPreset("tum_dynamics_pose");
  o.metrics.align = AlignmentMode::kNone;
  const PoseBenchmarkResult r = RunPoseBenchmark("tum_dynamics_pose", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.num_evaluated, 1u);
  EXPECT_EQ(r.ate, 0.5);
  EXPECT_EQ(r.rpe_trans, 0.0);  // relative motion is unchanged by a world translation
  EXPECT_EQ(r.rpe_rot_deg, 0.0);
}

TEST(PoseBenchmark, ScanNetFloat32PredictionsMatchEvalTrajAndRunStats) {
  testing::TempDir tmp;
  WriteScanNetScene(tmp.Sub("data/scans_test/scene0707_00"), 20);  // subset 0,3,...,18: 7 frames
  std::vector<Rigid3> noisy;
  for (int f = 0; f < 20; f += 3) noisy.push_back(NoisyPose(f, 0.05));
  const std::string pred = tmp.Sub("pred/scene0707_00");
  WritePrediction(pred, noisy, false);
  WriteText(pred + "/run_stats.jsonl",
            "{\"frames\":5,\"frames_per_second\":10.0,\"peak_resident_mb\":900}\n"
            "{\"frames\":7,\"frames_per_second\":12.5,\"peak_resident_mb\":1024.0}\n");
  const PoseBenchmarkResult r =
      RunPoseBenchmark("scannet_pose", PoseBenchmarkPreset("scannet_pose"), tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.sequences.size(), 1u);
  EXPECT_EQ(r.sequences[0].gt_frames, 7u);
  EXPECT_GT(r.ate, 1e-3);  // the wobble is not removable by Sim(3)
  WritePoseBenchmarkResult(r, tmp.Sub("out"));
  ExpectEqualsEvalTraj(r, tmp.Sub("out"));
  EXPECT_DOUBLE_EQ(r.mean_fps, 12.5);
  EXPECT_DOUBLE_EQ(r.peak_memory_mb, 1024.0);
  const std::string md = ReadFileToString(tmp.Sub("out/results.md"));
  char row[128];
  std::snprintf(row, sizeof(row), "| scene0707_00 | 7 | %.5f | %.5f | %.5f | 12.50 | 1024 |", r.ate, r.rpe_trans,
                r.rpe_rot_deg);
  EXPECT_NE(md.find(row), std::string::npos) << md;
}

TEST(PoseBenchmark, SintelAllFramesTwoSequencesMeanOfRounded) {
  testing::TempDir tmp;
  WriteSintelSequence(tmp.Sub("data"), "alley_2", 6);
  WriteSintelSequence(tmp.Sub("data"), "temple_3", 8);
  for (const auto& [seq, n, wobble] : {std::tuple<std::string, int, double>{"alley_2", 6, 0.02},
                                       std::tuple<std::string, int, double>{"temple_3", 8, 0.1}}) {
    std::vector<Rigid3> p;
    for (int f = 0; f < n; ++f) p.push_back(NoisyPose(f, wobble));
    WritePrediction(tmp.Sub("pred/" + seq), p, false);
  }
  const PoseBenchmarkResult r =
      RunPoseBenchmark("sintel_pose", PoseBenchmarkPreset("sintel_pose"), tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.sequences.size(), 2u);
  EXPECT_EQ(r.sequences[1].gt_frames, 8u);
  WritePoseBenchmarkResult(r, tmp.Sub("out"));
  ExpectEqualsEvalTraj(r, tmp.Sub("out"));
  EXPECT_EQ(r.num_with_stats, 0u);
}

TEST(PoseBenchmark, BadPredictionsAreInputErrors) {
  testing::TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 9);
  const PoseBenchmarkOptions o = PoseBenchmarkPreset("tum_dynamics_pose");
  CreateDirectories(tmp.Sub("pred"));
  EXPECT_THROW(RunPoseBenchmark("t", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);  // no sequence folder
  const std::string dir = tmp.Sub("pred/rgbd_dataset_freiburg3_walking_xyz");
  WritePrediction(dir, {GtPose(0), GtPose(3), GtPose(6)}, false);
  std::filesystem::remove(dir + "/camera/000001.npz");  // a gap
  EXPECT_THROW(RunPoseBenchmark("t", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
  WritePrediction(dir, {GtPose(0), GtPose(3), GtPose(6)}, false);
  WriteText(dir + "/run_stats.jsonl", "{\"frames\": 3}\n");  // fields missing
  EXPECT_THROW(RunPoseBenchmark("t", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
  EXPECT_THROW(PoseBenchmarkPreset("kitti_pose"), InputError);
}

TEST(PoseBenchmark, RejectedFramesAreMatchedThroughKeyframesJson) {
  testing::TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 14);  // subset 0, 3, 6, 9, 12
  // The run rejected stream frame 2 (GT frame 6): four outputs, for stream frames 0, 1, 3, 4.
  const std::string dir = tmp.Sub("pred/rgbd_dataset_freiburg3_walking_xyz");
  WritePrediction(dir, {NoisyPose(0, 0), NoisyPose(3, 0), NoisyPose(9, 0), NoisyPose(12, 0)}, true);
  const PoseBenchmarkOptions o = PoseBenchmarkPreset("tum_dynamics_pose");
  // Without keyframes.json the indices 0..3 are no TUM timestamps: nothing associates.
  PoseBenchmarkResult r = RunPoseBenchmark("tum_dynamics_pose", o, tmp.Sub("data"), tmp.Sub("pred"));
  EXPECT_FALSE(r.sequences[0].evaluated);
  WriteText(dir + "/keyframes.json",
            "{\"events\": [{\"frame\": 0, \"type\": \"frame\", \"output\": 0}, {\"frame\": 1, \"type\": \"frame\", "
            "\"output\": 1}, {\"frame\": 2, \"type\": \"rejection\"}, {\"frame\": 3, \"type\": \"frame\", "
            "\"output\": 2}, {\"frame\": 4, \"type\": \"frame\", \"output\": 3}]}");
  r = RunPoseBenchmark("tum_dynamics_pose", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_TRUE(r.sequences[0].evaluated) << r.sequences[0].skip_reason;
  EXPECT_TRUE(r.sequences[0].outputs_mapped_by_keyframes);
  EXPECT_EQ(r.sequences[0].metrics.num_poses, 4u);
  EXPECT_EQ(r.sequences[0].estimate.timestamps[2], r.sequences[0].ground_truth.timestamps[3]);
  EXPECT_EQ(r.ate, 0.0);  // the Sim(3)-moved copy of the four frames
  // An output pointing outside the subset is an error naming the file.
  WriteText(dir + "/keyframes.json",
            "{\"events\": [{\"frame\": 0, \"type\": \"frame\", \"output\": 0}, "
            "{\"frame\": 1, \"type\": \"frame\", \"output\": 1}, {\"frame\": 3, \"type\": \"frame\", \"output\": 2}, "
            "{\"frame\": 9, \"type\": \"frame\", \"output\": 3}]}");
  EXPECT_THROW(RunPoseBenchmark("tum_dynamics_pose", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
}

TEST(PoseBenchmark, ConfigFilesHoldThePresets) {
  for (const std::string& name : PoseBenchmarkNames()) {
    PoseBenchmarkOptions preset = PoseBenchmarkPreset(name);
    PoseBenchmarkOptions loaded;
    LoadOptionsFile(loaded, std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/" + name + ".yaml");
    EXPECT_EQ(ToYaml(loaded), ToYaml(preset)) << name;
  }
}

}  // namespace
}  // namespace rrr
