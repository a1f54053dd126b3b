// `rrr eval --benchmark ... --checkpoint`: the runner reconstructs each sequence of a tiny
// native-format fixture with the tiny parity checkpoint (tests/data/parity/r3_tiny_a) through the
// library (RunReconstruction on a dataset-sequence frame source), then scores the outputs. Checks:
// the sequence frame source feeds the network exactly what an image folder of the same images
// does; the written predictions are reconstruct's per-frame layout with one output per GT frame;
// each sequence's ATE equals `rrr eval-traj` on the written gt.tum / est.tum, and est.tum holds the
// poses of the reconstruction's own trajectory.tum; scoring the written predictions folder again
// with --predictions gives the same numbers; frames/s and peak memory reach the JSON and the table.
// Also through the command line: video depth in full mode, the 7-Scenes point map on its keyframes
// (Acc / Comp equal to eval-pointmap's function on the written clouds), robustness streams scored
// from the runs' keyframes.json, a long-sequence sweep with one run per length, --plan-only frame
// lists, and the argument errors.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "data_loaders/readers/reader_util.h"
#include "data_loaders/registry.h"
#include "eval/benchmark_common.h"
#include "eval/benchmark_depth.h"
#include "eval/benchmark_pointmap.h"
#include "eval/benchmark_pose.h"
#include "eval/benchmark_robustness.h"
#include "eval/sequence_frame_source.h"
#include "rrr/cli/commands.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/trajectory_io.h"
#include "rrr/reconstruct/reconstruct_run.h"
#include "tests/common/temp_dir.h"
#include "tests/eval/benchmark_test_fixtures.h"

namespace rrr {
namespace {

using namespace testing;  // NOLINT: the fixture writers

const std::string kData = RRR_TEST_DATA_DIR;

// Runs the rrr program's subcommands as main.cpp registers them; returns what they print.
std::string RunCli(std::vector<std::string> args) {
  CLI::App app{"rrr"};
  app.require_subcommand(1);
  cli::RegisterEval(app);
  cli::RegisterEvalTraj(app);
  std::reverse(args.begin(), args.end());  // CLI11's vector form takes the arguments reversed
  std::ostringstream captured;
  std::streambuf* old = std::cout.rdbuf(captured.rdbuf());
  try {
    app.parse(args);
  } catch (...) {
    std::cout.rdbuf(old);
    throw;
  }
  std::cout.rdbuf(old);
  return captured.str();
}

std::vector<std::string> CheckpointArgs() {
  return {"--checkpoint",   kData + "/parity/r3_tiny_a/weights.safetensors",
          "--model-config", kData + "/parity/r3_tiny_a/model.json",
          "--preset",       "official-local",
          "--set",          "reconstruct.input.size=56",
          "--set",          "reconstruct.output.progress=false"};
}

nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(ReadFileToString(path)); }

TEST(SequenceFrameSource, FeedsTheNetworkWhatAnImageFolderOfTheSameImagesDoes) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 7, 5000, true);  // subset 0, 3, 6
  DatasetOptions d;
  d.name = "tum_rgbd";
  d.root = tmp.Sub("data");
  const SequencePtr seq = OpenDataset(d)->OpenSequence("rgbd_dataset_freiburg3_walking_xyz");
  ASSERT_EQ(seq->size(), 3u);
  for (int i : {0, 3, 6}) WriteRgbImage(tmp.Sub("folder") + "/" + ZeroPad(i, 4) + ".png", TexturedRgb(i));
  FrameSourceOptions o;
  o.size = 56;
  auto from_sequence = OpenSequenceFrameSource(seq, o, "fixture");
  auto from_folder = OpenImageFolder(tmp.Sub("folder"), o);
  EXPECT_EQ(from_sequence->ExpectedFrames(), 3);
  for (int k = 0; k < 3; ++k) {
    const auto a = from_sequence->Next();
    const auto b = from_folder->Next();
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->index, k);
    EXPECT_EQ(a->source_index, k);
    EXPECT_EQ(a->name, seq->record(k).name);
    EXPECT_EQ(a->width, 56);
    EXPECT_EQ(a->height, 42);
    EXPECT_EQ(a->network_input, b->network_input);
    EXPECT_EQ(a->color.pixels, b->color.pixels);
  }
  EXPECT_FALSE(from_sequence->Next());
  // The stride of the source applies on top of the subset.
  o.frame_stride = 2;
  auto strided = OpenSequenceFrameSource(seq, o, "fixture");
  EXPECT_EQ(strided->ExpectedFrames(), 2);
  EXPECT_EQ(strided->Next()->source_index, 0);
  EXPECT_EQ(strided->Next()->source_index, 2);
  EXPECT_FALSE(strided->Next());
}

TEST(SequenceFrameSource, ImageListBringsOtherCamerasToTheFirstFramesSize) {
  TempDir tmp;
  WriteRgbImage(tmp.Sub("a.png"), TexturedRgb(0));  // 64 x 48
  cv::Mat portrait;
  cv::resize(TexturedRgb(1), portrait, cv::Size(30, 40));
  WriteRgbImage(tmp.Sub("b.png"), portrait);  // another camera, portrait
  WriteText(tmp.Sub("c.png"), "not an image");
  WriteRgbImage(tmp.Sub("d.png"), TexturedRgb(2));
  FrameSourceOptions o;
  o.size = 56;
  auto list =
      OpenImageListFrameSource({tmp.Sub("a.png"), tmp.Sub("b.png"), tmp.Sub("c.png"), tmp.Sub("d.png")}, o, "list");
  std::vector<SourceFrame> frames;
  while (auto f = list->Next()) frames.push_back(*f);
  ASSERT_EQ(frames.size(), 3u);
  for (const SourceFrame& f : frames) {
    EXPECT_EQ(f.width, 56);
    EXPECT_EQ(f.height, 42);
  }
  EXPECT_EQ(frames[2].source_index, 3);
  EXPECT_EQ(frames[2].index, 2);
  ASSERT_EQ(list->skipped().size(), 1u);
  EXPECT_EQ(list->skipped()[0].source_index, 2);
  // A frame of the first size is used as an image folder would use it.
  auto folder = OpenImageFolder(tmp.Sub(""), o);  // a.png, b.png (portrait, own size), c.png skipped, d.png
  const auto a = folder->Next();
  EXPECT_EQ(a->network_input, frames[0].network_input);
}

TEST(CheckpointBenchmark, TumPoseReconstructsEverySequenceAndMatchesEvalTraj) {
  TempDir tmp;
  const std::vector<std::string> names = {"rgbd_dataset_freiburg3_sitting_static",
                                          "rgbd_dataset_freiburg3_walking_xyz"};
  for (const auto& n : names) WriteTumSequence(tmp.Sub("data/" + n), 13, 5000, true);  // subset 0,3,..,12
  std::vector<std::string> args = {"eval",          "--benchmark", "tum_dynamics_pose", "--root",
                                   tmp.Sub("data"), "--out",       tmp.Sub("out")};
  for (const auto& a : CheckpointArgs()) args.push_back(a);
  const std::string table = RunCli(args);

  const nlohmann::json results = ReadJson(tmp.Sub("out") + "/results.json");
  ASSERT_EQ(results["sequences"].size(), 2u);
  EXPECT_EQ(results["num_evaluated"].get<int>(), 2);
  double sum = 0;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const nlohmann::json& s = results["sequences"][k];
    ASSERT_EQ(s["name"].get<std::string>(), names[k]);
    ASSERT_TRUE(s["evaluated"].get<bool>()) << s.dump();
    const std::string pred = tmp.Sub("out/predictions/" + names[k]);
    // reconstruct's layout, one output per ground-truth frame of the subset.
    for (int i = 0; i < 5; ++i) {
      EXPECT_TRUE(std::filesystem::exists(pred + "/camera/" + ZeroPad(i, 6) + ".npz")) << i;
      EXPECT_TRUE(std::filesystem::exists(pred + "/depth/" + ZeroPad(i, 6) + ".npy")) << i;
    }
    EXPECT_FALSE(std::filesystem::exists(pred + "/camera/000005.npz"));
    EXPECT_TRUE(std::filesystem::exists(pred + "/keyframes.json"));
    EXPECT_EQ(s["gt_frames"].get<int>(), 5);
    EXPECT_EQ(s["predicted_frames"].get<int>(), 5);
    // Run stats of this run.
    const nlohmann::json run = ReadJson(pred + "/eval_run.json");
    EXPECT_EQ(run["frames"].get<int>(), 5);
    EXPECT_EQ(run["mode"].get<std::string>(), "stream");
    EXPECT_GT(run["frames_per_second"].get<double>(), 0.0);
    EXPECT_GT(run["peak_resident_mb"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(s["frames_per_second"].get<double>(), run["frames_per_second"].get<double>());
    EXPECT_DOUBLE_EQ(s["peak_resident_mb"].get<double>(), run["peak_resident_mb"].get<double>());
    // ATE = rrr eval-traj on the written files.
    const std::string dir = tmp.Sub("out/" + names[k]);
    const nlohmann::json traj =
        nlohmann::json::parse(RunCli({"eval-traj", "--gt", dir + "/gt.tum", "--est", dir + "/est.tum", "--json"}));
    const double ate = traj["ate_rmse"].get<double>();
    EXPECT_GT(ate, 1e-6);  // random weights: a real, non-zero error
    EXPECT_EQ(s["ate"].get<double>(), RoundTo6Decimals(ate));
    EXPECT_NEAR(s["metrics"]["ate_rmse"].get<double>(), ate, 1e-12 * (1 + ate));
    EXPECT_NEAR(s["metrics"]["rpe_trans_rmse"].get<double>(), traj["rpe_trans_rmse"].get<double>(), 1e-12);
    sum += s["ate"].get<double>();
    // est.tum holds the reconstruction's own poses, with the GT timestamps.
    const Trajectory own = ReadTumTrajectory(pred + "/trajectory.tum");
    const Trajectory est = ReadTumTrajectory(dir + "/est.tum");
    const Trajectory gt = ReadTumTrajectory(dir + "/gt.tum");
    ASSERT_EQ(own.size(), 5u);
    ASSERT_EQ(est.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_EQ(est.timestamps[i], gt.timestamps[i]);
      EXPECT_LT((est.world_from_cam[i].translation() - own.world_from_cam[i].translation()).norm(), 1e-5);
      EXPECT_LT((est.world_from_cam[i].rotation() - own.world_from_cam[i].rotation()).norm(), 1e-5);
    }
  }
  EXPECT_NEAR(results["ate"].get<double>(), sum / 2, 1e-15);
  EXPECT_TRUE(results.contains("mean_frames_per_second"));
  EXPECT_NE(table.find(FormatFixed(results["sequences"][0]["frames_per_second"].get<double>(), 2)), std::string::npos)
      << table;

  // Scoring the written folder with --predictions reproduces the numbers (the stats come from eval_run.json).
  const PoseBenchmarkResult again = RunPoseBenchmark("tum_dynamics_pose", PoseBenchmarkPreset("tum_dynamics_pose"),
                                                     tmp.Sub("data"), tmp.Sub("out/predictions"));
  ASSERT_EQ(again.sequences.size(), 2u);
  EXPECT_EQ(again.ate, results["ate"].get<double>());
  EXPECT_EQ(again.mean_fps, results["mean_frames_per_second"].get<double>());
}

TEST(CheckpointBenchmark, SintelDepthFullModeScoresTheWrittenDepthMaps) {
  TempDir tmp;
  WriteSintelSequence(tmp.Sub("data"), "alley_2", 4, true);
  std::vector<std::string> args = {"eval",          "--benchmark", "sintel_depth",       "--root",
                                   tmp.Sub("data"), "--out",       tmp.Sub("out"),       "--mode",
                                   "full",          "--set",       "sequences=[alley_2]"};
  for (const auto& a : CheckpointArgs()) args.push_back(a);
  RunCli(args);
  const nlohmann::json results = ReadJson(tmp.Sub("out") + "/results.json");
  ASSERT_EQ(results["sequences"].size(), 1u);
  const nlohmann::json& s = results["sequences"][0];
  EXPECT_EQ(s["num_frames"].get<int>(), 4);
  const nlohmann::json run = ReadJson(tmp.Sub("out/predictions/alley_2/eval_run.json"));
  EXPECT_EQ(run["mode"].get<std::string>(), "full");
  EXPECT_EQ(run["frames"].get<int>(), 4);
  EXPECT_DOUBLE_EQ(s["frames_per_second"].get<double>(), run["frames_per_second"].get<double>());
  // The network's maps are 56 x 42, the GT 64 x 48: the runner resized them and scored a real error.
  const double abs_rel = s["abs_rel"].get<double>();
  EXPECT_GT(abs_rel, 0.0);
  DepthBenchmarkOptions o = DepthBenchmarkPreset("sintel_depth");
  o.sequences = {"alley_2"};
  const DepthBenchmarkResult again = RunDepthBenchmark("sintel_depth", o, tmp.Sub("data"), tmp.Sub("out/predictions"));
  EXPECT_EQ(again.evaluation.average.abs_rel, results["abs_rel"].get<double>());
  EXPECT_EQ(again.evaluation.sequences[0].abs_rel, abs_rel);
}

TEST(CheckpointBenchmark, SevenScenesPointmapReconstructsTheKeyframesOnly) {
  TempDir tmp;
  WriteSevenScenesSequence(tmp.Sub("data"), "chess", 1, 5, 64, 48);
  std::vector<std::string> args = {"eval",          "--benchmark", "sevenscenes_pointmap", "--root",
                                   tmp.Sub("data"), "--out",       tmp.Sub("out"),         "--set",
                                   "kf_every=2",    "--set",       "crop_size=32"};
  for (const auto& a : CheckpointArgs()) args.push_back(a);
  RunCli(args);
  const std::string pred = tmp.Sub("out/predictions/chess/seq-01");
  // Keyframes 0, 2, 4 only: three outputs.
  EXPECT_TRUE(std::filesystem::exists(pred + "/depth/000002.npy"));
  EXPECT_FALSE(std::filesystem::exists(pred + "/depth/000003.npy"));
  EXPECT_EQ(ReadJson(pred + "/eval_run.json")["frames"].get<int>(), 3);
  const nlohmann::json results = ReadJson(tmp.Sub("out/results.json"));
  ASSERT_EQ(results["scenes"].size(), 1u);
  const nlohmann::json& s = results["scenes"][0];
  EXPECT_EQ(s["frames"].get<int>(), 3);
  EXPECT_EQ(s["num_pred"].get<int>(), 3 * 32 * 32);
  EXPECT_GT(s["acc"].get<double>(), 1e-6);  // random weights: a real error
  EXPECT_TRUE(s.contains("frames_per_second"));
  // `rrr eval-pointmap` on the written clouds gives the scene's numbers.
  const PointmapMetrics m = EvaluatePointmapFiles(tmp.Sub("out/chess/seq-01/pred.ply"),
                                                  tmp.Sub("out/chess/seq-01/gt.ply"), PointmapEvalOptions{});
  EXPECT_NEAR(m.acc, s["acc"].get<double>(), 1e-9 * m.acc);
  EXPECT_NEAR(m.comp, s["comp"].get<double>(), 1e-9 * m.comp);
  EXPECT_NEAR(m.nc, s["nc"].get<double>(), 1e-9);
  // And --predictions on the written folder scores the same.
  PointmapBenchmarkOptions o = PointmapBenchmarkPreset("sevenscenes_pointmap");
  o.kf_every = 2;
  o.crop_size = 32;
  const PointmapBenchmarkResult again =
      RunPointmapBenchmark("sevenscenes_pointmap", o, tmp.Sub("data"), tmp.Sub("out/predictions"));
  EXPECT_NEAR(again.mean.acc, results["acc"].get<double>(), 1e-9 * again.mean.acc);
}

TEST(CheckpointBenchmark, RobustnessStreamsAreReconstructedAndScoredFromKeyframesJson) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 6);
  std::vector<std::string> args = {
      "eval",        "--benchmark", "eth3d_robustness",    "--root", tmp.Sub("data"), "--out", tmp.Sub("out"), "--set",
      "num_clean=5", "--set",       "num_distractors=[2]", "--set",  "trials=2"};
  for (const auto& a : CheckpointArgs()) args.push_back(a);
  args[std::find(args.begin(), args.end(), "official-local") - args.begin()] = "paper";  // the outlier gate on
  RunCli(args);
  RobustnessBenchmarkOptions o = RobustnessBenchmarkPreset("eth3d_robustness");
  o.num_clean = 5;
  o.num_distractors = {2};
  o.trials = 2;
  // The scores are those of the decisions in the runs' own keyframes.json files.
  std::vector<FilteringScore> courtyard;
  for (const PlannedStream& s : PlanRobustnessStreams(o, tmp.Sub("data"))) {
    const std::string dir = tmp.Sub("out/predictions/" + s.RelativeDir());
    ASSERT_TRUE(std::filesystem::exists(dir + "/keyframes.json")) << dir;
    EXPECT_EQ(ReadJson(dir + "/eval_run.json")["frames"].get<int>(), 7);
    std::vector<bool> is_distractor;
    for (const PlannedFrame& f : s.frames) is_distractor.push_back(f.is_distractor);
    if (s.scene == "courtyard") {
      courtyard.push_back(ScoreFiltering(is_distractor, ReadKeyframesDecisions(dir + "/keyframes.json", 7)));
    }
  }
  ASSERT_EQ(courtyard.size(), 2u);
  const nlohmann::json results = ReadJson(tmp.Sub("out/results.json"));
  const RobustnessBenchmarkResult again =
      RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("out/predictions"));
  EXPECT_DOUBLE_EQ(again.settings[0].per_scene[0].bfs, AverageFilteringScores(courtyard).bfs);
  EXPECT_DOUBLE_EQ(results["settings"][0]["bfs"].get<double>(), again.settings[0].mean.bfs);
}

TEST(EvalCli, PlanOnlyListsTheFramesOfEachLength) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_sitting_static"), 5, 5000, true);
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 9, 5000, true);
  const std::string table = RunCli({"eval", "--benchmark", "tum_dynamics_pose_long", "--root", tmp.Sub("data"), "--out",
                                    tmp.Sub("out"), "--plan-only", "--set", "lengths=[4,8]"});
  EXPECT_NE(table.find("left out (fewer than 8 frames): rgbd_dataset_freiburg3_sitting_static"), std::string::npos)
      << table;
  const std::string n8 = ReadFileToString(tmp.Sub("out/plan/n8/rgbd_dataset_freiburg3_walking_xyz.txt"));
  EXPECT_EQ(std::count(n8.begin(), n8.end(), '\n'), 8);
  EXPECT_TRUE(std::filesystem::exists(tmp.Sub("out/plan/n4/rgbd_dataset_freiburg3_sitting_static.txt")));
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("out/plan/n8/rgbd_dataset_freiburg3_sitting_static.txt")));
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("out/results.json")));
  // The short benchmark's plan: stride 3, so frames 0, 3, 6 of the 9-frame sequence.
  RunCli({"eval", "--benchmark", "tum_dynamics_pose", "--root", tmp.Sub("data"), "--out", tmp.Sub("short"),
          "--plan-only"});
  const std::string plan = ReadFileToString(tmp.Sub("short/plan/rgbd_dataset_freiburg3_walking_xyz.txt"));
  EXPECT_EQ(std::count(plan.begin(), plan.end(), '\n'), 3);
  EXPECT_NE(plan.find("\n2\t"), std::string::npos);
}

TEST(CheckpointBenchmark, LongPoseSweepReconstructsOneRunPerLength) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 7, 5000, true);
  std::vector<std::string> args = {"eval",         "--benchmark",   "tum_dynamics_pose_long",
                                   "--root",       tmp.Sub("data"), "--out",
                                   tmp.Sub("out"), "--set",         "lengths=[4,6,9]"};
  for (const auto& a : CheckpointArgs()) args.push_back(a);
  const std::string table = RunCli(args);
  const nlohmann::json j = ReadJson(tmp.Sub("out/results.json"));
  ASSERT_EQ(j["lengths"].size(), 3u);
  for (int k : {0, 1}) {
    const int n = k == 0 ? 4 : 6;
    const std::string tag = "n" + std::to_string(n);
    EXPECT_TRUE(j["lengths"][k]["evaluated"].get<bool>());
    EXPECT_EQ(
        ReadJson(tmp.Sub("out/predictions/" + tag + "/rgbd_dataset_freiburg3_walking_xyz/eval_run.json"))["frames"]
            .get<int>(),
        n);
    const nlohmann::json r = ReadJson(tmp.Sub("out/" + tag + "/results.json"));
    EXPECT_EQ(r["sequences"][0]["gt_frames"].get<int>(), n);
    EXPECT_EQ(j["lengths"][k]["ate"].get<double>(), r["ate"].get<double>());
    EXPECT_GT(j["lengths"][k]["mean_frames_per_second"].get<double>(), 0.0);
  }
  EXPECT_FALSE(j["lengths"][2]["evaluated"].get<bool>());  // 9 > 7 frames
  EXPECT_NE(table.find("| 9 | 0 | n/a"), std::string::npos) << table;
  // The compute-cost figure's numbers: frames / s and peak memory per length, as in results.json.
  const std::string csv = ReadFileToString(tmp.Sub("out/compute_cost.csv"));
  char line[160];
  std::snprintf(line, sizeof(line), "4,1,%.6g,%.6g\n", j["lengths"][0]["mean_frames_per_second"].get<double>(),
                j["lengths"][0]["peak_resident_mb"].get<double>());
  EXPECT_EQ(csv.rfind("length,num_sequences,mean_frames_per_second,peak_resident_mb\n", 0), 0u) << csv;
  EXPECT_NE(csv.find(line), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n9,0,,\n"), std::string::npos) << csv;
  EXPECT_EQ(ReadFileToString(tmp.Sub("out/compute_cost.svg")).rfind("<svg", 0), 0u);
}

// What a user who gives no --preset gets: each run's options.yaml holds the paper's protocol for its
// benchmark (all-reference fusion; the gate on for the 90-frame pose benchmarks, a single pass
// without gate or resets for the long-sequence ones).
TEST(CheckpointBenchmark, WithoutPresetTheRunsUseThePapersProtocol) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 7, 5000, true);
  std::vector<std::string> checkpoint;
  for (const auto& a : CheckpointArgs()) checkpoint.push_back(a);
  const auto preset = std::find(checkpoint.begin(), checkpoint.end(), "--preset");
  checkpoint.erase(preset, preset + 2);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--benchmark", "tum_dynamics_pose", "--out", tmp.Sub("pose")}, tmp.Sub("pose/predictions")},
      {{"--benchmark", "tum_dynamics_pose_long", "--out", tmp.Sub("long"), "--set", "lengths=[4]"},
       tmp.Sub("long/predictions/n4")}};
  for (const auto& [benchmark_args, predictions] : cases) {
    std::vector<std::string> args = {"eval", "--root", tmp.Sub("data")};
    args.insert(args.end(), benchmark_args.begin(), benchmark_args.end());
    args.insert(args.end(), checkpoint.begin(), checkpoint.end());
    RunCli(args);
    const std::string run = predictions + "/rgbd_dataset_freiburg3_walking_xyz";
    StreamOptions used;  // the stream section of the run's resolved options
    LoadOptionsFile(used, run + "/options.yaml", "stream");
    const bool single_pass = benchmark_args[1] == "tum_dynamics_pose_long";
    EXPECT_EQ(ReadJson(run + "/eval_run.json")["preset"].get<std::string>(),
              single_pass ? "paper-single-pass" : "paper");
    EXPECT_EQ(used.aggregation.top_k, 0);
    EXPECT_EQ(used.gate.enabled, !single_pass);
    EXPECT_EQ(used.segment.reset_on_loss_of_track, !single_pass);
  }
}

// `rrr eval --table pose` over a root that holds only TUM-dynamics: its runs are those of
// `--benchmark tum_dynamics_pose`, the table puts the paper's streaming R^3 row beside this run's, and
// Sintel / ScanNet are listed as skipped.
TEST(EvalCli, TableRunsTheBenchmarksWithDataAndPrintsThePapersRow) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/tum/rgbd_dataset_freiburg3_walking_xyz"), 13, 5000, true);
  std::vector<std::string> args = {"eval", "--table", "pose", "--root", tmp.Sub("data"), "--out", tmp.Sub("out")};
  for (const auto& a : CheckpointArgs()) args.push_back(a);
  const auto preset = std::find(args.begin(), args.end(), "--preset");
  args.erase(preset, preset + 2);
  const std::string printed = RunCli(args);
  const std::string md = ReadFileToString(tmp.Sub("out/table.md"));
  EXPECT_EQ(printed, md);
  const nlohmann::json tum = ReadJson(tmp.Sub("out/run/tum_dynamics_pose/results.json"));
  EXPECT_EQ(ReadJson(tmp.Sub(
                "out/run/tum_dynamics_pose/predictions/rgbd_dataset_freiburg3_walking_xyz/eval_run.json"))["preset"]
                .get<std::string>(),
            "paper");
  const std::string run_row = "| this run | skipped | skipped | skipped | " + FormatFixed(tum["ate"].get<double>(), 3) +
                              " | " + FormatFixed(tum["rpe_trans"].get<double>(), 3) + " | " +
                              FormatFixed(tum["rpe_rot_deg"].get<double>(), 3) + " | skipped | skipped | skipped |";
  EXPECT_NE(md.find(run_row), std::string::npos) << md;
  EXPECT_NE(
      md.find("| paper: R^3 (streaming) | 0.115 | 0.068 | 0.548 | 0.018 | 0.010 | 0.320 | 0.038 | 0.016 | 0.480 |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("- sintel_pose: no dataset folder " + tmp.Sub("data") + "/sintel"), std::string::npos) << md;
  EXPECT_NE(md.find("- scannet_pose: no dataset folder"), std::string::npos) << md;
  const nlohmann::json table = ReadJson(tmp.Sub("out/table.json"));
  EXPECT_EQ(table["skipped"].size(), 2u);
  EXPECT_DOUBLE_EQ(table["rows"][0]["values"][3].get<double>(), tum["ate"].get<double>());
  EXPECT_TRUE(table["rows"][0]["values"][0].is_null());
  // Benchmark options cannot be changed for a whole table; an unknown table is named.
  std::vector<std::string> bad = args;
  bad.push_back("--set");
  bad.push_back("metrics.align=se3");
  EXPECT_THROW(RunCli(bad), InputError);
  bad = args;
  bad[2] = "no-such-table";
  try {
    RunCli(bad);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("aggregation-ablation"), std::string::npos) << e.what();
  }
}

// --sweep: one run per value, each in its own folder, and a table whose cells are those runs' own results.
TEST(EvalCli, SweepRunsTheBenchmarkOncePerValue) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 13, 5000, true);
  std::vector<std::string> args = {"eval",         "--benchmark",   "tum_dynamics_pose",
                                   "--root",       tmp.Sub("data"), "--out",
                                   tmp.Sub("out"), "--sweep",       "reconstruct.stream.aggregation.top_k=1,0"};
  for (const auto& a : CheckpointArgs()) args.push_back(a);
  const std::string md = RunCli(args);
  EXPECT_EQ(md, ReadFileToString(tmp.Sub("out/sweep.md")));
  for (const std::string value : {"1", "0"}) {
    const std::string dir = tmp.Sub("out/reconstruct.stream.aggregation.top_k=" + value);
    const nlohmann::json results = ReadJson(dir + "/results.json");
    StreamOptions used;
    LoadOptionsFile(used, dir + "/predictions/rgbd_dataset_freiburg3_walking_xyz/options.yaml", "stream");
    EXPECT_EQ(used.aggregation.top_k, std::stoi(value));
    const std::string row = "| " + value + " | " + FormatFixed(results["ate"].get<double>(), 4) + " | " +
                            FormatFixed(results["rpe_trans"].get<double>(), 4) + " | " +
                            FormatFixed(results["rpe_rot_deg"].get<double>(), 3) + " |";
    EXPECT_NE(md.find(row), std::string::npos) << md;
  }
  EXPECT_EQ(ReadJson(tmp.Sub("out/sweep.json"))["rows"].size(), 2u);
  std::vector<std::string> bad = args;
  *std::find(bad.begin(), bad.end(), "reconstruct.stream.aggregation.top_k=1,0") = "top_k";  // no values
  EXPECT_THROW(RunCli(bad), InputError);
}

TEST(CheckpointBenchmark, ArgumentErrors) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_dataset_freiburg3_walking_xyz"), 4, 5000, true);
  std::vector<std::string> both = {"eval",  "--benchmark",  "tum_dynamics_pose", "--root",       tmp.Sub("data"),
                                   "--out", tmp.Sub("out"), "--predictions",     tmp.Sub("data")};
  for (const auto& a : CheckpointArgs()) both.push_back(a);
  try {
    RunCli(both);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--checkpoint"), std::string::npos) << e.what();
  }
  try {
    RunCli({"eval", "--benchmark", "tum_dynamics_pose", "--root", tmp.Sub("data"), "--out", tmp.Sub("out"),
            "--predictions", tmp.Sub("data"), "--set", "reconstruct.input.size=56"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("without --checkpoint"), std::string::npos) << e.what();
  }
  // A robustness clean prefix shorter than the gate's calibration would let a distractor set the baseline.
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("eth3d/" + s), 6);
  std::vector<std::string> short_prefix = {"eval",           "--benchmark", "eth3d_robustness",    "--root",
                                           tmp.Sub("eth3d"), "--out",       tmp.Sub("out_eth3d"),  "--set",
                                           "num_clean=5",    "--set",       "num_distractors=[2]", "--set",
                                           "trials=1",       "--set",       "calibration_prefix=3"};
  for (const auto& a : CheckpointArgs()) short_prefix.push_back(a);
  short_prefix[std::find(short_prefix.begin(), short_prefix.end(), "official-local") - short_prefix.begin()] = "paper";
  try {
    RunCli(short_prefix);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration_prefix >= 4"), std::string::npos) << e.what();
  }
  std::vector<std::string> bad_key = {"eval",         "--benchmark",   "tum_dynamics_pose",
                                      "--root",       tmp.Sub("data"), "--out",
                                      tmp.Sub("out"), "--set",         "reconstruct.input.no_such_key=1"};
  for (const auto& a : CheckpointArgs()) bad_key.push_back(a);
  try {
    RunCli(bad_key);
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_key"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rrr
