// tests/cli/resume_cli_test: `rrr reconstruct --resume`. A run stopped by SIGTERM keeps a resume
// snapshot beside its complete outputs, and the same command with --resume ends with the files of
// an uninterrupted run (with and without voxel averaging of the points); a folder that cannot be
// continued (finished, other options, full-context mode, no snapshot) is refused with the reason.
// The SIGKILL side is in kill_cli_test.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rrr_process.h"
#include "run_command.h"
#include "same_reconstruction.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using namespace testing;  // rrr::testing: the CLI test helpers (run_command.h, rrr_process.h)

const std::string kSourceDir = testing::SourceDir();

std::vector<std::string> ReconstructArgs(const fs::path& frames, const fs::path& out,
                                         const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"reconstruct",
                                   "--input",
                                   frames.string(),
                                   "--checkpoint",
                                   kSourceDir + "/models/r3_tiny_synthetic.safetensors",
                                   "--out",
                                   out.string(),
                                   "--set",
                                   "output.progress=false",
                                   "--set",
                                   "output.stats_every=7"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::string Quoted(const std::vector<std::string>& args) {
  std::string line;
  for (const std::string& a : args) line += (line.empty() ? "'" : " '") + a + "'";
  return line;
}

// Starts a run, stops it with SIGTERM once it wrote its `after`-th frame; returns its exit status
// (-1 when it ended before that frame).
int RunAndStop(const std::vector<std::string>& args, const fs::path& out, int after, const fs::path& log) {
  const pid_t pid = SpawnRrr(args, log, log);
  char marker[32];
  std::snprintf(marker, sizeof(marker), "%06d.png", after);
  if (!testing::WaitUntil(pid, [&] { return fs::exists(out / "color" / marker); })) return -1;
  kill(pid, SIGTERM);
  return ExitCodeOf(pid);
}

void StopResumeAndCompare(const std::vector<std::string>& extra, const char* name) {
  TempDir dir(std::string("rrr_cli_resume_") + name);
  const fs::path frames = dir.path() / "frames", whole = dir.path() / "whole", out = dir.path() / "out";
  ASSERT_EQ(RunRrr("synth --out '" + frames.string() + "' --frames 150 --width 112 --height 84").exit_code, 0);
  const auto reference = RunRrr(Quoted(ReconstructArgs(frames / "color", whole, extra)));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  ASSERT_EQ(RunAndStop(ReconstructArgs(frames / "color", out, extra), out, 40, dir.path() / "stopped.log"), 143)
      << ReadWholeFile(dir.path() / "stopped.log");
  EXPECT_NE(ReadWholeFile(dir.path() / "stopped.log").find("--resume continues the run"), std::string::npos);
  ASSERT_TRUE(fs::exists(out / "resume" / "state.safetensors"));
  // The stopped run's outputs are complete for its frames, and stay so while it waits for --resume.
  EXPECT_TRUE(fs::exists(out / "trajectory.tum"));
  EXPECT_TRUE(fs::exists(out / "points.ply"));
  std::vector<std::string> resume = ReconstructArgs(frames / "color", out, extra);
  resume.push_back("--resume");
  const auto resumed = RunRrr(Quoted(resume));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("resumed after frame"), std::string::npos) << resumed.out;
  EXPECT_FALSE(fs::exists(out / "resume"));
  testing::ExpectSameReconstruction(whole, out);
}

TEST(CliResume, SigtermThenResumeEndsWithTheUninterruptedFiles) { StopResumeAndCompare({}, "plain"); }

TEST(CliResume, SigtermThenResumeWithVoxelAveragedPoints) {
  StopResumeAndCompare({"--set", "output.voxel_size=0.05"}, "voxels");
}

TEST(CliResume, RefusesWhatItCannotContinueAndSaysWhy) {
  TempDir dir("rrr_cli_resume_refusals");
  const fs::path frames = dir.path() / "frames", out = dir.path() / "out";
  ASSERT_EQ(RunRrr("synth --out '" + frames.string() + "' --frames 150 --width 112 --height 84").exit_code, 0);
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = ReconstructArgs(frames / "color", out, extra);
    return Quoted(args);
  };
  // A finished run: nothing to resume.
  ASSERT_EQ(RunRrr(with({"--max-frames", "5"})).exit_code, 0);
  auto finished = RunRrr(with({"--max-frames", "5", "--resume"}));
  EXPECT_EQ(finished.exit_code, 1);
  EXPECT_NE(finished.err.find("nothing to resume"), std::string::npos) << finished.err;
  // Stopped, then resumed with other options: the differing option is named.
  fs::remove_all(out / "color");
  ASSERT_EQ(RunAndStop(ReconstructArgs(frames / "color", out, {}), out, 20, dir.path() / "stopped.log"), 143);
  auto other = RunRrr(with({"--set", "stream.keyframes.novelty_threshold=0.5", "--resume"}));
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.err.find("novelty_threshold"), std::string::npos) << other.err;
  EXPECT_TRUE(fs::exists(out / "resume" / "state.safetensors")) << "a refused resume leaves the state";
  // Full-context mode keeps no partial state.
  auto full = RunRrr(with({"--mode", "full", "--resume"}));
  EXPECT_EQ(full.exit_code, 1);
  EXPECT_NE(full.err.find("full-context mode"), std::string::npos) << full.err;
  // A run without snapshots cannot be resumed; a fresh run clears the old state.
  fs::remove_all(out / "color");
  ASSERT_EQ(RunAndStop(ReconstructArgs(frames / "color", out, {"--set", "output.resume_interval_s=-1"}), out, 20,
                       dir.path() / "stopped2.log"),
            143)
      << ReadWholeFile(dir.path() / "stopped2.log");
  EXPECT_FALSE(fs::exists(out / "resume"));
  auto none = RunRrr(with({"--set", "output.resume_interval_s=-1", "--resume"}));
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("resume_interval_s"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace rrr
