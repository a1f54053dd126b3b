// The `rrr` program as a user runs it: help, version, eval-traj output and errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace rrr {
namespace {

using testing::RunRrr;
const std::string kTrajectories = std::string(RRR_TEST_DATA_DIR) + "/trajectories/";

TEST(Cli, HelpListsSubcommandsAndVersionPrints) {
  const auto help = RunRrr("--help");
  EXPECT_EQ(help.exit_code, 0);
  // Grouped by job, one line per subcommand, each subcommand once; the long text in its own --help.
  const std::vector<std::string> groups = {
      "Reconstruct:", "Train and deploy:", "Evaluate:", "Data and developer tools:"};
  std::size_t at = 0;
  for (const std::string& g : groups) {
    const std::size_t found = help.out.find("\n" + g + "\n", at);
    ASSERT_NE(found, std::string::npos) << g << " missing or out of order in\n" << help.out;
    at = found;
  }
  int listed = 0;
  std::istringstream lines(help.out.substr(help.out.find("\nReconstruct:\n")));
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  ", 0) != 0) continue;
    ++listed;
    EXPECT_LE(line.size(), 100u) << line;
  }
  EXPECT_EQ(listed, 17) << help.out;
  for (const char* name :
       {"reconstruct", "demo", "view", "convert", "train", "export", "model-info", "forward", "eval", "eval-traj",
        "eval-depth", "eval-pointmap", "eval-pairs", "plot-log", "synth", "data-check", "simulate-stream"}) {
    EXPECT_NE(help.out.find("\n  " + std::string(name) + " "), std::string::npos) << name;
  }
  const auto reconstruct = RunRrr("reconstruct --help");
  EXPECT_EQ(reconstruct.exit_code, 0);
  EXPECT_NE(reconstruct.out.find("written frame by frame into --out"), std::string::npos) << reconstruct.out;
  const auto version = RunRrr("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out.rfind("rrr ", 0), 0u) << version.out;
  const auto none = RunRrr("");
  EXPECT_NE(none.exit_code, 0);
}

TEST(Cli, EvalTrajJsonIsOneObjectWithTheEvoNumbers) {
  const auto r = RunRrr("eval-traj --gt " + kTrajectories + "KITTI_00_gt.txt --est " + kTrajectories +
                        "KITTI_00_ORB.txt --format kitti --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if stdout is not exactly one JSON value
  EXPECT_EQ(j["num_poses"].get<int>(), 4541);
  EXPECT_EQ(j["num_rpe_pairs"].get<int>(), 4540);
  EXPECT_NEAR(j["scale"].get<double>(), 1.00469807645, 1e-10);
  EXPECT_NEAR(j["ate_rmse"].get<double>() / 0.937709073611, 1.0, 1e-9);
  EXPECT_NEAR(j["rpe_trans_rmse"].get<double>() / 0.0278224533436, 1.0, 1e-9);
  EXPECT_NEAR(j["rpe_rot_rmse_deg"].get<double>() / 0.114973520892, 1.0, 1e-9);
}

TEST(Cli, EvalTrajTableAndAlignmentModes) {
  const std::string files =
      "--gt " + kTrajectories + "freiburg1_xyz-groundtruth.txt --est " + kTrajectories + "freiburg1_xyz-rgbdslam.txt";
  const auto table = RunRrr("eval-traj " + files);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("ATE"), std::string::npos);
  EXPECT_NE(table.out.find("785"), std::string::npos);
  const auto se3 = RunRrr("eval-traj " + files + " --align se3 --json");
  ASSERT_EQ(se3.exit_code, 0) << se3.err;
  EXPECT_EQ(nlohmann::json::parse(se3.out)["scale"].get<double>(), 1.0);
  EXPECT_EQ(nlohmann::json::parse(se3.out)["align"].get<std::string>(), "se3");
  // An enum option takes only its names; the error lists them and --help shows them with the default.
  const auto bad = RunRrr("eval-traj " + files + " --align affine");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("affine"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("sim3"), std::string::npos) << bad.err;
  const auto help = RunRrr("eval-traj --help");
  // The --align line lists the names and the default (CLI11 2.3 writes "=sim3", 2.4 "[sim3]").
  const std::size_t at = help.out.find("--align");
  ASSERT_NE(at, std::string::npos) << help.out;
  const std::string line = help.out.substr(at, help.out.find('\n', at) - at);
  EXPECT_NE(line.find("{sim3,se3,none}"), std::string::npos) << line;
  EXPECT_TRUE(line.find("=sim3") != std::string::npos || line.find("[sim3]") != std::string::npos) << line;
}

TEST(Cli, BadInputExitsNonZeroWithAMessageOnStderr) {
  const auto dir = std::filesystem::temp_directory_path() / ("rrr_cli_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string bad = (dir / "bad.txt").string();
  std::ofstream(bad) << "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 zero 1\n";
  const auto r = RunRrr("eval-traj --gt " + kTrajectories + "freiburg1_xyz-groundtruth.txt --est " + bad);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;

  const auto missing = RunRrr("eval-traj --gt /nonexistent.txt --est " + bad);
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_FALSE(missing.err.empty());
  const auto format = RunRrr("eval-traj --gt " + bad + " --est " + bad + " --format euroc");
  EXPECT_NE(format.exit_code, 0);
  const auto kitti_len = RunRrr("eval-traj --gt " + kTrajectories + "KITTI_00_gt.txt --est " + kTrajectories +
                                "freiburg1_xyz-rgbdslam.txt --format kitti");
  EXPECT_NE(kitti_len.exit_code, 0);  // a TUM file is not a KITTI file
  EXPECT_NE(kitti_len.err.find("freiburg1_xyz-rgbdslam.txt"), std::string::npos) << kitti_len.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rrr
