// The metric, simulation and data subcommands as a user runs them: JSON on stdout with the
// reference values, files written where asked, clear failures on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace rrr {
namespace {

using testing::RunRrr;
const std::string kData = RRR_TEST_DATA_DIR;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void ExpectRelative(double actual, double expected, double tolerance) {
  EXPECT_LE(std::abs(actual - expected), tolerance * std::abs(expected)) << actual << " vs " << expected;
}

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("rrr_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(CliEvalDepth, ReproducesTheReferenceInBothModes) {
  const auto reference = ReadJson(kData + "/depth_eval/reference.json");
  for (const std::string mode : {"median", "scale"}) {
    SCOPED_TRACE(mode);
    const auto r = RunRrr("eval-depth --pred " + kData + "/depth_eval/pred --gt " + kData + "/depth_eval/gt --align " +
                          mode + " --max-depth 70 --clip-pred 70 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& ref = reference["modes"][mode];
    ExpectRelative(j["scale"].get<double>(), ref["scale"].get<double>(), 1e-9);
    ExpectRelative(j["abs_rel"].get<double>(), ref["abs_rel"].get<double>(), 1e-9);
    ExpectRelative(j["delta_1_25"].get<double>(), ref["delta_1_25"].get<double>(), 1e-9);
    EXPECT_EQ(j["num_valid"].get<long>(), ref["num_valid"].get<long>());
  }
  const auto bad =
      RunRrr("eval-depth --pred " + kData + "/depth_eval/pred --gt " + kData + "/trajectories --align median");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_FALSE(bad.err.empty());
}

TEST(CliEvalPointmap, ReproducesTheOpen3dReference) {
  const auto reference = ReadJson(kData + "/pointmap/example_reference.json");
  const auto r = RunRrr("eval-pointmap --pred " + kData + "/pointmap/example_pred.ply --gt " + kData +
                        "/pointmap/example_gt.ply --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"acc", "acc_med", "comp", "comp_med", "nc", "nc_med"}) {
    SCOPED_TRACE(key);
    ExpectRelative(j[key].get<double>(), reference[key].get<double>(), 1e-6);
  }
  const auto bad =
      RunRrr("eval-pointmap --pred " + kData + "/pointmap/README.md --gt " + kData + "/pointmap/example_gt.ply");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("README.md"), std::string::npos) << bad.err;
}

TEST(CliSimulateStream, PrintsTheDocumentedSummary) {
  const auto r = RunRrr("simulate-stream --gt " + kData +
                        "/trajectories/freiburg1_xyz-groundtruth.txt --format tum "
                        "--stride 3 --max-frames 300 --seed 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"ate_rmse", "ate_rmse_chain", "peak_context", "keyframes", "distractor_reject_rate", "clean_accept_rate"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_LT(j["ate_rmse"].get<double>(), j["ate_rmse_chain"].get<double>());
  EXPECT_LE(j["peak_context"].get<int>(), 101);
  const auto bad = RunRrr("simulate-stream --gt " + kData + "/trajectories/KITTI_00_gt.txt --format tum");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("KITTI_00_gt.txt"), std::string::npos) << bad.err;
}

TEST(CliSynthAndDataCheck, AGeneratedSequencePassesTheCheckAndAPlantedGapFails) {
  const auto dir = TempDir("synth");
  const std::string seq = (dir / "seq").string();
  const auto synth = RunRrr("synth --out " + seq + " --frames 3 --seed 5 --width 56 --height 42");
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  for (const char* file : {"color/000000.png", "depth/000002.npy", "camera/000001.npz", "trajectory.tum"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "seq" / file)) << file;
  }
  const auto ok = RunRrr("data-check --dataset frame_folder --root " + seq);
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
  std::filesystem::remove(dir / "seq" / "depth" / "000001.npy");
  const auto gap = RunRrr("data-check --dataset frame_folder --root " + seq);
  EXPECT_NE(gap.exit_code, 0);
  EXPECT_NE((gap.out + gap.err).find("000001"), std::string::npos) << gap.out << gap.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rrr
