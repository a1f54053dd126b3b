// tests/cli/write_failure_cli_test: `rrr reconstruct` and `rrr train` on a disk that fills up. The
// child process runs under RLIMIT_FSIZE (no file may grow past a few KiB, so a write fails with
// EFBIG exactly as on a full file system, SIGXFSZ ignored): the program must stop with an error
// naming the file it could not write, leave no temporary file behind, and leave the previous run's
// outputs / checkpoint complete and readable.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "rrr/io/npy.h"
#include "rrr/io/trajectory_io.h"
#include "rrr_process.h"
#include "run_command.h"
#include "tests/common/temp_dir.h"
#include "tiny_train_config.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using namespace testing;  // rrr::testing: the CLI test helpers (run_command.h, rrr_process.h)

const std::string kSourceDir = testing::SourceDir();

// Runs the rrr program with `args` in a child whose files cannot grow past `max_file_bytes`;
// stderr goes to `err`. Returns the exit status (-1 when it did not exit normally).
int RunRrrWithFileSizeLimit(const std::vector<std::string>& args, rlim_t max_file_bytes, const fs::path& err) {
  std::vector<std::string> strings{RRR_PROGRAM};
  strings.insert(strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  const std::string err_path = err.string();
  const pid_t pid = fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    const rlimit limit{max_file_bytes, max_file_bytes};
    setrlimit(RLIMIT_FSIZE, &limit);
    signal(SIGXFSZ, SIG_IGN);  // the write then fails with EFBIG instead of killing the process
    const int fd = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 2);
      dup2(fd, 1);
    }
    execv(RRR_PROGRAM, argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CliWriteFailures, ReconstructOnAFullDiskNamesTheFileAndKeepsThePreviousRun) {
  TempDir dir("rrr_cli_full_disk_reconstruct");
  const fs::path frames = dir.path() / "frames", out = dir.path() / "out";
  ASSERT_EQ(RunRrr("synth --out '" + frames.string() + "' --frames 6 --width 168 --height 126").exit_code, 0);
  const std::vector<std::string> args = {"reconstruct",
                                         "--input",
                                         (frames / "color").string(),
                                         "--checkpoint",
                                         kSourceDir + "/models/r3_tiny_synthetic.safetensors",
                                         "--out",
                                         out.string(),
                                         "--set",
                                         "output.progress=false"};
  ASSERT_EQ(RunRrrWithFileSizeLimit(args, RLIM_INFINITY, dir.path() / "first.log"), 0)
      << ReadWholeFile(dir.path() / "first.log");
  const std::string trajectory = ReadWholeFile(out / "trajectory.tum");
  ASSERT_EQ(ReadTumTrajectory((out / "trajectory.tum").string()).size(), 6u);
  // The same run again, into the same folder, on a "disk" where no file may exceed 8 KiB: options.yaml
  // (5 KiB) is written, the first frame's colour image or depth map (168 x 126 float32, 83 KiB; the bundled
  // model's input size) is not.
  const int status = RunRrrWithFileSizeLimit(args, 8192, dir.path() / "full.log");
  const std::string log = ReadWholeFile(dir.path() / "full.log");
  EXPECT_EQ(status, 1) << log;  // rrr::Error: the message, exit 1
  EXPECT_NE(log.find("rrr: error: "), std::string::npos) << log;
  EXPECT_NE(log.find("write failed"), std::string::npos) << log;
  EXPECT_TRUE(log.find((out / "depth" / "000000.npy").string()) != std::string::npos ||
              log.find((out / "color" / "000000.png").string()) != std::string::npos)
      << log;
  EXPECT_TRUE(testing::TemporaryFiles(out).empty()) << testing::TemporaryFiles(out).front();
  // The first run's outputs are all still there and complete.
  EXPECT_EQ(ReadWholeFile(out / "trajectory.tum"), trajectory);
  for (const auto& e : fs::directory_iterator(out / "depth")) EXPECT_NO_THROW(ReadNpy(e.path().string())) << e.path();
  EXPECT_EQ(ReadNpy((out / "depth" / "000005.npy").string()).shape, (std::vector<int64_t>{126, 168}));
}

TEST(CliWriteFailures, TrainOnAFullDiskNamesTheCheckpointAndKeepsThePreviousOne) {
  TempDir dir("rrr_cli_full_disk_train");
  const fs::path run = dir.path() / "run";
  const std::string config = testing::WriteTinyTrainConfig(dir.path(), 4, 2);
  const auto first = RunRrr("train --config '" + config + "' --out '" + run.string() + "' --stop-after 2");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const fs::path checkpoint = run / "checkpoints" / "ckpt_00000002.pt";
  ASSERT_TRUE(fs::exists(checkpoint));
  const std::string saved = ReadWholeFile(checkpoint);
  // Resuming under a 64 KiB file-size limit: the metrics lines fit, the step-4 checkpoint does not.
  const int status =
      RunRrrWithFileSizeLimit({"train", "--config", config, "--out", run.string()}, 64 * 1024, dir.path() / "full.log");
  const std::string log = ReadWholeFile(dir.path() / "full.log");
  EXPECT_EQ(status, 1) << log;  // rrr::Error: the message, exit 1
  EXPECT_NE(log.find("rrr: error: "), std::string::npos) << log;
  EXPECT_NE(log.find("write failed"), std::string::npos) << log;
  EXPECT_NE(log.find("ckpt_00000004.pt"), std::string::npos) << log;
  EXPECT_TRUE(testing::TemporaryFiles(run).empty()) << testing::TemporaryFiles(run).front();
  EXPECT_FALSE(fs::exists(run / "checkpoints" / "ckpt_00000004.pt"));
  EXPECT_EQ(ReadWholeFile(checkpoint), saved);
  // ... and a later run with room resumes from it.
  const auto resumed = RunRrr("train --config '" + config + "' --out '" + run.string() + "'");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("trained steps 2..4"), std::string::npos) << resumed.out;
}

}  // namespace
}  // namespace rrr
