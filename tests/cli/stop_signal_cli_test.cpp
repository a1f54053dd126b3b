// tests/cli/stop_signal_cli_test: `rrr reconstruct` and `rrr train` stopped by SIGTERM / SIGINT in
// the middle of a run finish the current frame or step, leave complete outputs (no temporary
// files, every aggregate file valid and covering the frames done; a checkpoint to resume from) and
// exit with 128 + the signal.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "rrr_process.h"
#include "run_command.h"
#include "tiny_train_config.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using namespace testing;  // rrr::testing: the CLI test helpers (run_command.h, rrr_process.h)

const std::string kSourceDir = testing::SourceDir();

TEST(CliStopSignals, ReconstructStoppedBySigtermWritesTheFramesDoneAndExits143) {
  TempDir dir("rrr_cli_stop_reconstruct");
  const fs::path frames = dir.path() / "frames", out = dir.path() / "out";
  ASSERT_EQ(RunRrr("synth --out '" + frames.string() + "' --frames 150 --width 112 --height 84").exit_code, 0);
  const pid_t pid = SpawnRrr({"reconstruct", "--input", (frames / "color").string(), "--checkpoint",
                              kSourceDir + "/models/r3_tiny_synthetic.safetensors", "--out", out.string(), "--set",
                              "output.progress=false", "--set", "output.stats_every=1"},
                             dir.path() / "stdout", dir.path() / "stderr");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(WaitUntil(pid, [&] { return fs::exists(out / "color" / "000004.png"); }))
      << "the run ended before its fifth frame: " << ReadWholeFile(dir.path() / "stderr");
  kill(pid, SIGTERM);
  EXPECT_EQ(ExitCodeOf(pid), 143) << ReadWholeFile(dir.path() / "stderr");
  EXPECT_NE(ReadWholeFile(dir.path() / "stdout").find("stopped by SIGTERM"), std::string::npos);

  EXPECT_TRUE(TemporaryFiles(out).empty()) << TemporaryFiles(out).front();
  int written = 0;
  for (const auto& e : fs::directory_iterator(out / "color")) written += e.path().extension() == ".png";
  EXPECT_GE(written, 5);
  EXPECT_LT(written, 150);
  // Every aggregate file is complete and covers exactly the frames written.
  int poses = 0;
  std::ifstream trajectory(out / "trajectory.tum");
  for (std::string line; std::getline(trajectory, line);) poses += !line.empty() && line[0] != '#';
  EXPECT_EQ(poses, written);
  std::ifstream keyframes(out / "keyframes.json");
  const nlohmann::json kf = nlohmann::json::parse(keyframes);  // throws on a torn file
  EXPECT_EQ(kf["segments"][0]["frames"].get<int>(), written);
  int stats = 0;
  std::ifstream run_stats(out / "run_stats.jsonl");
  for (std::string line; std::getline(run_stats, line);) {
    EXPECT_NO_THROW({
      const nlohmann::json parsed = nlohmann::json::parse(line);
      (void)parsed;
    }) << line;
    ++stats;
  }
  EXPECT_EQ(stats, written);
  EXPECT_TRUE(fs::exists(out / "points.ply"));
  EXPECT_TRUE(fs::exists(out / "colmap" / "images.txt"));
}

TEST(CliStopSignals, TrainStoppedBySigintCheckpointsExits130AndResumes) {
  TempDir dir("rrr_cli_stop_train");
  const fs::path run = dir.path() / "run";
  const std::string config = testing::WriteTinyTrainConfig(dir.path(), 2000, 1000);
  const pid_t pid =
      SpawnRrr({"train", "--config", config, "--out", run.string()}, dir.path() / "stdout", dir.path() / "stderr");
  ASSERT_GT(pid, 0);
  auto logged_steps = [&] {
    std::ifstream log(run / "metrics.jsonl");
    int n = 0;
    for (std::string line; std::getline(log, line);) ++n;
    return n;
  };
  ASSERT_TRUE(WaitUntil(pid, [&] { return logged_steps() >= 2; })) << ReadWholeFile(dir.path() / "stderr");
  kill(pid, SIGINT);
  EXPECT_EQ(ExitCodeOf(pid), 130) << ReadWholeFile(dir.path() / "stderr");
  const std::string out = ReadWholeFile(dir.path() / "stdout");
  EXPECT_NE(out.find("stopped by SIGINT after step"), std::string::npos) << out;
  const int steps = logged_steps();
  EXPECT_GE(steps, 2);
  EXPECT_LT(steps, 2000);
  EXPECT_TRUE(TemporaryFiles(run).empty());
  EXPECT_FALSE(fs::exists(run / "final.safetensors"));
  // The same command resumes from the checkpoint the stop wrote.
  const auto resumed =
      RunRrr("train --config '" + config + "' --out '" + run.string() + "' --stop-after " + std::to_string(steps + 1));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("trained steps " + std::to_string(steps) + ".." + std::to_string(steps + 1)),
            std::string::npos)
      << resumed.out;
}

}  // namespace
}  // namespace rrr
