// tests/cli/kill_cli_test: `rrr reconstruct` and `rrr train` killed with SIGKILL at 20 seeded random
// moments each. After every kill, every output file is complete and valid or absent (only the
// temporaries of the killed writes, "*.tmp.<pid>.<n>", may be torn, and the next run into the folder
// removes them; resume/ holds the working state of a resumable run); the reconstruction then goes on
// with --resume and ends with the files of an uninterrupted run, and training resumes from its last
// checkpoint and finishes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "rrr/io/colmap_model.h"
#include "rrr/io/image_io.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/ply.h"
#include "rrr/io/trajectory_io.h"
#include "rrr_process.h"
#include "run_command.h"
#include "same_reconstruction.h"
#include "tests/common/temp_dir.h"
#include "tiny_train_config.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using namespace testing;  // rrr::testing: the CLI test helpers (run_command.h, rrr_process.h)

const std::string kSourceDir = testing::SourceDir();
constexpr int kKills = 20;

// Runs `args` and kills the process with SIGKILL after `delay` (or lets it finish first).
// Returns true when the kill landed (the process was still running).
bool RunAndKill(const std::vector<std::string>& args, std::chrono::milliseconds delay, const fs::path& log) {
  const pid_t pid = testing::SpawnRrr(args, log, log);
  const auto until = std::chrono::steady_clock::now() + delay;
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return WIFSIGNALED(status);
}

bool IsTemporary(const fs::path& p) { return p.filename().string().find(".tmp.") != std::string::npos; }

// Every file below `dir` that is not a temporary parses as what its name says; returns the number
// of files checked. A failure names the file.
int ExpectEveryOutputValid(const fs::path& dir) {
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || IsTemporary(e.path())) continue;
    const std::string path = e.path().string(), ext = e.path().extension().string();
    try {
      if (ext == ".npy") {
        ReadNpy(path);
      } else if (ext == ".npz") {
        ReadNpz(path);
      } else if (ext == ".png") {
        ReadImageRgb8(path);
      } else if (ext == ".ply") {
        ReadPly(path);
      } else if (ext == ".tum") {
        ReadTumTrajectory(path);
      } else if (ext == ".json") {
        const nlohmann::json parsed = nlohmann::json::parse(ReadWholeFile(path));  // throws on a broken file
        (void)parsed;
      } else if (ext == ".jsonl") {
        std::ifstream in(path);
        for (std::string line; std::getline(in, line);) {
          const nlohmann::json parsed = nlohmann::json::parse(line);
          (void)parsed;
        }
      } else if (ext == ".yaml") {
        EXPECT_FALSE(ReadWholeFile(path).empty()) << path;
      } else if (e.path().filename() == "cameras.txt") {
        ReadColmapModelText(e.path().parent_path().string());
      } else {
        continue;
      }
      ++checked;
    } catch (const std::exception& error) {
      ADD_FAILURE() << path << " is torn or invalid: " << error.what();
    }
  }
  return checked;
}

TEST(CliKills, ReconstructKilledAtTwentyMomentsResumesToTheUninterruptedFiles) {
  TempDir dir("rrr_cli_kill_reconstruct");
  const fs::path frames = dir.path() / "frames", out = dir.path() / "out", whole = dir.path() / "whole";
  ASSERT_EQ(RunRrr("synth --out '" + frames.string() + "' --frames 30 --width 112 --height 84").exit_code, 0);
  auto args_into = [&](const fs::path& folder) {
    std::vector<std::string> args = {"reconstruct",
                                     "--input",
                                     (frames / "color").string(),
                                     "--checkpoint",
                                     kSourceDir + "/models/r3_tiny_synthetic.safetensors",
                                     "--out",
                                     folder.string(),
                                     "--set",
                                     "output.progress=false",
                                     "--set",
                                     "output.stats_every=1",
                                     "--set",
                                     "output.resume_interval_s=0"};
    // A run killed after its first snapshot is resumed, so the kills also land in resumed runs.
    if (fs::exists(folder / "resume" / "state.safetensors")) args.push_back("--resume");
    return args;
  };
  // One whole run sets the time range of the kills and is the reference.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_FALSE(RunAndKill(args_into(whole), std::chrono::milliseconds(120000), dir.path() / "whole.log"));
  const auto duration = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start);
  ASSERT_FALSE(fs::exists(whole / "resume")) << "a finished run keeps no resume state";
  std::mt19937 random(20261223);
  std::uniform_int_distribution<int> moment(0, static_cast<int>(duration.count()));
  int landed = 0, mid_run_temporaries = 0, resumed = 0;
  for (int k = 0; k < kKills; ++k) {
    const std::vector<std::string> args = args_into(out);
    resumed += args.back() == "--resume";
    landed += RunAndKill(args, std::chrono::milliseconds(moment(random)), dir.path() / "kill.log");
    if (!fs::exists(out)) continue;  // killed before it made the folder
    mid_run_temporaries += !testing::TemporaryFiles(out).empty();
    ExpectEveryOutputValid(out);
  }
  EXPECT_GE(landed, kKills / 2) << "most kills should land while the program runs (" << duration.count() << " ms runs)";
  EXPECT_GE(resumed, kKills / 4) << "most killed runs had a snapshot to resume from";
  // A last run (resumed when there is a state) into the same folder removes what the killed runs
  // left and ends with the files of the uninterrupted run.
  ASSERT_FALSE(RunAndKill(args_into(out), std::chrono::milliseconds(120000), dir.path() / "last.log"))
      << ReadWholeFile(dir.path() / "last.log");
  EXPECT_TRUE(testing::TemporaryFiles(out).empty()) << testing::TemporaryFiles(out).front();
  EXPECT_FALSE(fs::exists(out / "resume"));
  EXPECT_GE(ExpectEveryOutputValid(out), 30 * 4);
  EXPECT_EQ(ReadTumTrajectory((out / "trajectory.tum").string()).size(), 30u);
  testing::ExpectSameReconstruction(whole, out);
  RecordProperty("kills_landed", landed);
  RecordProperty("runs_resumed", resumed);
  RecordProperty("kills_with_temporaries", mid_run_temporaries);
}

TEST(CliKills, TrainKilledAtTwentyMomentsResumesAndFinishes) {
  TempDir dir("rrr_cli_kill_train");
  const fs::path run = dir.path() / "run";
  const std::string config = testing::WriteTinyTrainConfig(dir.path(), 400, 3);
  const std::vector<std::string> args = {"train", "--config", config, "--out", run.string()};
  std::mt19937 random(1223);
  std::uniform_int_distribution<int> moment(300, 2500);
  int landed = 0;
  for (int k = 0; k < kKills; ++k) {
    landed += RunAndKill(args, std::chrono::milliseconds(moment(random)), dir.path() / "kill.log");
    if (!fs::exists(run)) continue;
    ExpectEveryOutputValid(run);
    // The pointer always names a checkpoint that is there.
    if (fs::exists(run / "checkpoints" / "latest")) {
      std::string latest = ReadWholeFile(run / "checkpoints" / "latest");
      while (!latest.empty() && (latest.back() == '\n' || latest.back() == '\r')) latest.pop_back();
      EXPECT_TRUE(fs::exists(run / "checkpoints" / latest)) << latest;
    }
  }
  EXPECT_EQ(landed, kKills);  // 400 steps take far longer than the latest kill
  // On a loaded machine the program may not reach its first checkpoint before the latest of the
  // random kills: kill later runs until one exists, so that the resume below starts from one.
  for (int wait_ms = 4000; !fs::exists(run / "checkpoints" / "latest") && wait_ms <= 64000; wait_ms *= 2) {
    RunAndKill(args, std::chrono::milliseconds(wait_ms), dir.path() / "kill.log");
    if (fs::exists(run)) ExpectEveryOutputValid(run);
  }
  ASSERT_TRUE(fs::exists(run / "checkpoints" / "latest")) << "no checkpoint within 64 s of a start";
  // The same command resumes from the last checkpoint and trains to the end.
  const auto resumed = RunRrr("train --config '" + config + "' --out '" + run.string() + "'");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(resumed.out.find("trained steps 0.."), std::string::npos) << "did not resume: " << resumed.out;
  EXPECT_NE(resumed.out.find("..400 of 400"), std::string::npos) << resumed.out;
  EXPECT_TRUE(testing::TemporaryFiles(run).empty()) << testing::TemporaryFiles(run).front();
  EXPECT_TRUE(fs::exists(run / "final.safetensors"));
  ExpectEveryOutputValid(run);
}

}  // namespace
}  // namespace rrr
