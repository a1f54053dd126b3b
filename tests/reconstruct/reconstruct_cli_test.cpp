// `rrr reconstruct` as the program parses it: the subcommand registered on a CLI11 app exactly as
// rrr/cli/main.cpp does, run on the parity stream (every output written), and its argument errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rrr/cli/commands.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npz.h"
#include "rrr/io/trajectory_io.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

const std::string kData = RRR_TEST_DATA_DIR;

void RunCli(std::vector<std::string> args) {
  CLI::App app{"rrr"};
  app.require_subcommand(1);
  cli::RegisterReconstruct(app);
  std::reverse(args.begin(), args.end());  // CLI11's vector form takes the arguments reversed
  app.parse(args);
}

TEST(ReconstructCli, RunsOnATensorInputWithPresetStrideAndSets) {
  const fs::path out =
      fs::temp_directory_path() /
      ("rrr_reconstruct_cli_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  RunCli({"reconstruct",
          "--input",
          kData + "/reconstruct/r3_tiny_a/inputs.safetensors",
          "--input-key",
          "stream_images",
          "--checkpoint",
          kData + "/parity/r3_tiny_a/weights.safetensors",
          "--model-config",
          kData + "/parity/r3_tiny_a/model.json",
          "--out",
          out.string(),
          "--preset",
          "official-local",
          "--frame-stride",
          "2",
          "--max-frames",
          "4",
          "--intrinsics",
          "40,41,28,21",
          "--set",
          "output.progress=false",
          "--set",
          "output.voxel_size=0.05"});
  const Trajectory traj = ReadTumTrajectory((out / "trajectory.tum").string());
  EXPECT_EQ(traj.timestamps, (std::vector<double>{0, 1, 2, 3}));  // 4 of the 10 frames at stride 2
  const auto cam = ReadNpz((out / "camera/000003.npz").string());
  EXPECT_EQ(cam.at("intrinsics").ToFloat64(), (std::vector<double>{40, 0, 28, 0, 41, 21, 0, 0, 1}));
  std::ifstream kin(out / "keyframes.json");
  const nlohmann::json kf = nlohmann::json::parse(kin);
  std::vector<int64_t> sources;
  for (const auto& e : kf["events"]) {
    if (e["type"] == "frame") sources.push_back(e["source_index"].get<int64_t>());
  }
  EXPECT_EQ(sources, (std::vector<int64_t>{0, 2, 4, 6}));
  const std::string yaml = ReadFileToString((out / "options.yaml").string());
  EXPECT_NE(yaml.find("voxel_size: 0.05"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("frame_stride: 2"), std::string::npos) << yaml;
  fs::remove_all(out);
}

fs::path TempOut(const std::string& tag) {
  return fs::temp_directory_path() /
         ("rrr_reconstruct_cli_" + tag + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
}

std::vector<std::string> TinyModelArgs() {
  return {"--checkpoint",   kData + "/parity/r3_tiny_a/weights.safetensors",
          "--model-config", kData + "/parity/r3_tiny_a/model.json",
          "--set",          "output.progress=false"};
}

nlohmann::json Keyframes(const fs::path& out) {
  std::ifstream in(out / "keyframes.json");
  return nlohmann::json::parse(in);
}

// An image folder with a corrupt file in the middle streams through; the file is skipped and recorded.
TEST(ReconstructCli, CorruptFrameInTheMiddleIsSkippedAndRecorded) {
  const fs::path in = TempOut("folder_in"), out = TempOut("folder_out");
  fs::create_directories(in);
  for (int k = 0; k < 4; ++k) {
    cv::Mat m(84, 112, CV_8UC3);
    for (int y = 0; y < 84; ++y)
      for (int x = 0; x < 112; ++x)
        m.at<cv::Vec3b>(y, x) = cv::Vec3b((x * 2 + 9 * k) % 256, (y * 3 + k) % 256, (x + y) % 256);
    cv::imwrite((in / ("f" + std::to_string(k < 2 ? k : k + 1) + ".png")).string(), m);
  }
  std::ofstream(in / "f2.png", std::ios::binary) << "\x89PNG broken";
  std::vector<std::string> args = {"reconstruct", "--input", in.string(), "--out",        out.string(),
                                   "--size",      "56",      "--preset",  "official-test"};
  for (const auto& a : TinyModelArgs()) args.push_back(a);
  RunCli(args);
  const nlohmann::json kf = Keyframes(out);
  std::vector<std::string> names;
  std::string skipped;
  for (const auto& e : kf["events"]) {
    if (e["type"] == "frame") names.push_back(e["name"]);
    if (e["type"] == "skipped") skipped = e["name"];
  }
  EXPECT_EQ(names, (std::vector<std::string>{"f0.png", "f1.png", "f3.png", "f4.png"}));
  EXPECT_EQ(skipped, "f2.png");
  EXPECT_TRUE(fs::exists(out / "depth/000003.npy"));
  const cv::Mat color = cv::imread((out / "color/000000.png").string());
  EXPECT_EQ(color.cols, 56);  // 112 x 84 -> long edge 56: 56 x 42
  EXPECT_EQ(color.rows, 42);
  fs::remove_all(in);
  fs::remove_all(out);
}

// Every kind of bad frame in a folder -- truncated, zero-length, not an image, another size -- is
// skipped with its reason and recorded; the stream goes on. --strict stops at the first one instead.
TEST(ReconstructCli, EveryKindOfBadFrameIsSkippedAndStrictStops) {
  const fs::path in = TempOut("bad_in"), out = TempOut("bad_out");
  fs::create_directories(in);
  auto pattern = [](int k, int w, int h) {
    cv::Mat m(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.at<cv::Vec3b>(y, x) = cv::Vec3b((x * 2 + 9 * k) % 256, (y * 3 + k) % 256, (x + y) % 256);
    return m;
  };
  cv::imwrite((in / "f0.png").string(), pattern(0, 112, 84));
  std::vector<uchar> png;
  cv::imencode(".png", pattern(1, 112, 84), png);
  std::ofstream(in / "f1.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), png.size() / 2);                // truncated
  std::ofstream(in / "f2.png", std::ios::binary);                                       // zero length
  std::ofstream(in / "f3.jpg", std::ios::binary) << "just some text, not a picture\n";  // not an image
  cv::imwrite((in / "f4.png").string(), pattern(4, 84, 112));                           // portrait
  cv::imwrite((in / "f5.png").string(), pattern(5, 112, 84));
  std::vector<std::string> args = {"reconstruct", "--input", in.string(), "--out",        out.string(),
                                   "--size",      "56",      "--preset",  "official-test"};
  for (const auto& a : TinyModelArgs()) args.push_back(a);
  RunCli(args);
  std::vector<std::string> names;
  std::map<std::string, std::string> skipped;
  const nlohmann::json kf = Keyframes(out);
  for (const auto& e : kf["events"]) {
    if (e["type"] == "frame") names.push_back(e["name"]);
    if (e["type"] == "skipped") skipped[e["name"]] = e["reason"];
  }
  EXPECT_EQ(names, (std::vector<std::string>{"f0.png", "f5.png"}));
  ASSERT_EQ(skipped.size(), 4u);
  EXPECT_EQ(skipped["f1.png"], "cannot be decoded as an image");
  EXPECT_EQ(skipped["f2.png"], "cannot be decoded as an image");
  EXPECT_EQ(skipped["f3.jpg"], "cannot be decoded as an image");
  EXPECT_EQ(skipped["f4.png"], "is 84 x 112, the first frame 112 x 84");
  args.push_back("--strict");
  try {
    RunCli(args);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f1.png"), std::string::npos) << e.what();
  }
  fs::remove_all(in);
  fs::remove_all(out);
}

// A real clip (Debian opencv-doc) decodes, is resized as the official code does and reaches every output.
TEST(ReconstructCli, RealVideoStreamsThroughToEveryOutput) {
  const std::string clip = "/usr/share/doc/opencv-doc/examples/data/tree.avi";
  if (!fs::exists(clip)) GTEST_SKIP() << clip << " absent (install opencv-doc)";
  const fs::path out = TempOut("video");
  std::vector<std::string> args = {"reconstruct", "--input",      clip, "--out",    out.string(),    "--size",
                                   "56",          "--max-frames", "3",  "--preset", "official-local"};
  for (const auto& a : TinyModelArgs()) args.push_back(a);
  RunCli(args);
  for (const char* f : {"color/000002.png", "depth/000002.npy", "conf/000002.npy", "camera/000002.npz",
                        "trajectory.tum", "points.ply", "colmap/cameras.txt", "colmap/images.txt",
                        "colmap/points3D.txt", "keyframes.json", "run_stats.jsonl", "options.yaml"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_EQ(ReadTumTrajectory((out / "trajectory.tum").string()).size(), 3u);
  fs::remove_all(out);
}

// --mode full: the whole clip in one bidirectional forward, refined poses written like a stream's.
TEST(ReconstructCli, FullContextModeWritesTheSameLayout) {
  const fs::path out = TempOut("full");
  std::vector<std::string> args = {"reconstruct",
                                   "--input",
                                   kData + "/reconstruct/r3_tiny_a/inputs.safetensors",
                                   "--input-key",
                                   "stream_images",
                                   "--out",
                                   out.string(),
                                   "--mode",
                                   "full",
                                   "--max-frames",
                                   "5"};
  for (const auto& a : TinyModelArgs()) args.push_back(a);
  RunCli(args);
  const Trajectory traj = ReadTumTrajectory((out / "trajectory.tum").string());
  ASSERT_EQ(traj.size(), 5u);
  EXPECT_TRUE(traj.world_from_cam[0].Matrix().isIdentity(1e-12));  // T_1 fixed by the pose graph
  EXPECT_GT(traj.world_from_cam[4].translation().norm(), 0.0);
  EXPECT_EQ(ReadNpz((out / "camera/000004.npz").string()).at("pose").shape, (std::vector<int64_t>{4, 4}));
  const std::string yaml = ReadFileToString((out / "options.yaml").string());
  EXPECT_NE(yaml.find("mode: full"), std::string::npos) << yaml;
  fs::remove_all(out);
}

TEST(ReconstructCli, BadArgumentsAreClearErrors) {
  const std::string ckpt = kData + "/parity/r3_tiny_a/weights.safetensors";
  const std::string out = TempOut("bad_arguments").string();  // never written: each call fails first
  EXPECT_THROW(RunCli({"reconstruct", "--input", "x", "--checkpoint", ckpt, "--out", out, "--mode", "offline"}),
               CLI::ValidationError);
  try {
    RunCli({"reconstruct", "--input", "x", "--checkpoint", ckpt, "--out", out, "--intrinsics", "1,2,3"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fx,fy,cx,cy"), std::string::npos) << e.what();
  }
  try {
    RunCli({"reconstruct", "--input", "x", "--checkpoint", ckpt, "--out", out, "--set", "stream.nope=1"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stream.nope"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rrr
