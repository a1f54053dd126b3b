// tests/cli/live_cli_test: `rrr reconstruct --input -` on PPM frames written into a pipe, paced: frame
// N+1 is sent only after frame N's outputs (its camera file and its trajectory.tum line) are on disk,
// so the run must process each frame as it arrives and flush trajectory.tum per frame. Also: a live
// source refuses --resume, and a stream that ends inside a frame is an error naming the frame.
#include <unistd.h>

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "rrr/io/image_io.h"
#include "tests/cli/rrr_process.h"
#include "tests/cli/run_command.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;
using namespace testing;  // rrr::testing: the CLI test helpers (run_command.h, rrr_process.h)

std::string Ppm(const Image8& image) {
  std::string bytes =
      "P6\n# rrr test frame\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  bytes.append(reinterpret_cast<const char*>(image.pixels.data()), image.pixels.size());
  return bytes;
}

// rrr reconstruct reading its stdin from a pipe; `*feed` is the pipe's write end.
pid_t SpawnLive(const fs::path& out, const fs::path& log, int* feed, const std::vector<std::string>& extra = {}) {
  int fds[2];
  EXPECT_EQ(pipe(fds), 0);
  std::vector<std::string> args = {"reconstruct",
                                   "--input",
                                   "-",
                                   "--checkpoint",
                                   testing::SourceDir() + "/models/r3_tiny_synthetic.safetensors",
                                   "--out",
                                   out.string(),
                                   "--set",
                                   "output.progress=false"};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = testing::SpawnRrr(args, log, log, fds[0], fds[1]);
  close(fds[0]);
  *feed = fds[1];
  return pid;
}

bool WriteAll(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

int64_t TumLines(const fs::path& path) {
  std::ifstream in(path);
  int64_t lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty() && line[0] != '#';
  return lines;
}

TEST(CliLive, PipedFramesAreReconstructedOneByOneAsTheyArrive) {
  std::signal(SIGPIPE, SIG_IGN);  // a dead reader must fail the write, not kill the test
  TempDir dir("rrr_cli_live");
  const fs::path frames = dir.path() / "frames", out = dir.path() / "out", log = dir.path() / "run.log";
  ASSERT_EQ(RunRrr("synth --out '" + frames.string() + "' --frames 8 --width 112 --height 84").exit_code, 0);
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(frames / "color")) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  ASSERT_EQ(images.size(), 8u);

  int feed = -1;
  const pid_t pid = SpawnLive(out, log, &feed);
  for (size_t n = 0; n < images.size(); ++n) {
    ASSERT_TRUE(WriteAll(feed, Ppm(ReadImageRgb8(images[n].string())))) << ReadWholeFile(log);
    char camera[32];
    std::snprintf(camera, sizeof(camera), "%06zu.npz", n);
    // Frame n's outputs must appear while frame n + 1 has not been sent.
    const bool written = testing::WaitUntil(pid, [&] {
      return fs::exists(out / "camera" / camera) && TumLines(out / "trajectory.tum") == static_cast<int64_t>(n + 1);
    });
    ASSERT_TRUE(written) << "frame " << n << " was not written before the next one was sent\n" << ReadWholeFile(log);
  }
  close(feed);  // the end of the stream
  ASSERT_EQ(testing::ExitCodeOf(pid), 0) << ReadWholeFile(log);
  EXPECT_EQ(TumLines(out / "trajectory.tum"), 8);
  const nlohmann::json keyframes = nlohmann::json::parse(ReadWholeFile(out / "keyframes.json"));
  EXPECT_EQ(keyframes["events"][0]["name"], "stdin frame 0");
  EXPECT_FALSE(fs::exists(out / "resume"));  // a live source keeps no resume state
  EXPECT_NE(ReadWholeFile(log).find("PPM frames on standard input"), std::string::npos);
}

TEST(CliLive, LiveInputRefusesResumeAndNamesATruncatedFrame) {
  std::signal(SIGPIPE, SIG_IGN);
  TempDir dir("rrr_cli_live_bad");
  const std::string model = testing::SourceDir() + "/models/r3_tiny_synthetic.safetensors";
  const auto resume =
      RunRrr("reconstruct --input - --checkpoint '" + model + "' --out '" + dir.path().string() + "/a' --resume");
  EXPECT_EQ(resume.exit_code, 1);
  EXPECT_NE(resume.err.find("a live source cannot be resumed"), std::string::npos) << resume.err;
  // Half a frame, then the end of the input.
  Image8 image(112, 84, 3);
  const std::string ppm = Ppm(image);
  int feed = -1;
  const fs::path log = dir.path() / "run.log";
  const pid_t pid = SpawnLive(dir.path() / "b", log, &feed);
  WriteAll(feed, ppm + ppm.substr(0, ppm.size() / 2));
  close(feed);
  EXPECT_EQ(testing::ExitCodeOf(pid), 1);
  EXPECT_NE(ReadWholeFile(log).find("stdin frame 1: ends inside its pixels"), std::string::npos) << ReadWholeFile(log);
}

}  // namespace
}  // namespace rrr
