// `rrr reconstruct` as the program parses it: the subcommand registered on a CLI11 app exactly as
// rrr/cli/main.cpp does, run on the parity stream (every output written), and its argument errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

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
  const fs::path out = fs::temp_directory_path() /
                       ("rrr_reconstruct_cli_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  RunCli({"reconstruct", "--input", kData + "/reconstruct/r3_tiny_a/inputs.safetensors", "--input-key", "stream_images",
       "--checkpoint", kData + "/parity/r3_tiny_a/weights.safetensors", "--model-config",
       kData + "/parity/r3_tiny_a/model.json", "--out", out.string(), "--preset", "official-local", "--frame-stride",
       "2", "--max-frames", "4", "--intrinsics", "40,41,28,21", "--set", "output.progress=false", "--set",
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

TEST(ReconstructCli, BadArgumentsAreClearErrors) {
  const std::string ckpt = kData + "/parity/r3_tiny_a/weights.safetensors";
  EXPECT_THROW(RunCli({"reconstruct", "--input", "x", "--checkpoint", ckpt, "--out", "/tmp/x", "--mode", "offline"}),
               CLI::ValidationError);
  try {
    RunCli({"reconstruct", "--input", "x", "--checkpoint", ckpt, "--out", "/tmp/x", "--intrinsics", "1,2,3"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fx,fy,cx,cy"), std::string::npos) << e.what();
  }
  try {
    RunCli({"reconstruct", "--input", "x", "--checkpoint", ckpt, "--out", "/tmp/x", "--set", "stream.nope=1"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stream.nope"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rrr
