// tests/cli/export_cli_test: the hand-off files of `rrr demo` as the next tools read them. The COLMAP
// model is checked by COLMAP itself (model_analyzer: observations and track lengths; bundle_adjuster:
// it runs and does not raise the reprojection error), transforms.json against trajectory.tum,
// scene.glb by the Khronos glTF validator, and `rrr convert` remakes the model in binary. The COLMAP
// and validator checks are skipped, saying so, where `colmap` or node and the validator are not
// installed (scripts/setup.sh installs them).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include <nlohmann/json.hpp>

#include "rrr/io/colmap_model.h"
#include "rrr/io/trajectory_io.h"
#include "tests/cli/run_command.h"
#include "tests/common/temp_dir.h"
#include "tests/export/gltf_validator.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;
using namespace testing;  // rrr::testing: the CLI test helpers (run_command.h, rrr_process.h)

bool HaveColmap() { return RunShell("command -v colmap").exit_code == 0; }

// The number after `label` in COLMAP's log (it logs to stderr through glog), or NaN.
double LoggedNumber(const std::string& log, const std::string& label) {
  std::smatch m;
  if (std::regex_search(log, m, std::regex(label + R"(\s*:\s*([-+0-9.eE]+))"))) return std::stod(m[1]);
  return std::nan("");
}

// Mean distance in pixels between each observation's keypoint and its point's projection.
double MeanReprojectionError(const ColmapModel& model) {
  double sum = 0.0;
  int64_t n = 0;
  for (const auto& [id, point] : model.points3D) {
    for (const auto& [image_id, index] : point.track) {
      const ColmapImage& image = model.images.at(image_id);
      const ColmapCamera& camera = model.cameras.at(image.camera_id);
      const Eigen::Vector3d x = image.CamFromWorld() * point.xyz;
      const Eigen::Vector2d uv(camera.params[0] * x.x() / x.z() + camera.params[2],
                               camera.params[1] * x.y() / x.z() + camera.params[3]);
      const ColmapPoint2D& kp = image.points2D.at(static_cast<size_t>(index));
      sum += (uv - Eigen::Vector2d(kp.x, kp.y)).norm();
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : std::nan("");
}

TEST(CliExport, DemoHandOffsAreReadByColmapAndNerfstudiosConventions) {
  TempDir dir("rrr_cli_export");
  const auto demo = RunRrr("demo --out '" + dir.path().string() + "' --json");
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  const fs::path out = dir.path() / "reconstruction";

  // transforms.json: each transform_matrix is trajectory.tum's pose with the camera y and z negated.
  const nlohmann::json transforms = nlohmann::json::parse(testing::ReadWholeFile(out / "transforms.json"));
  const Trajectory tum = ReadTumTrajectory((out / "trajectory.tum").string());
  ASSERT_EQ(transforms.at("frames").size(), tum.size());
  double worst = 0.0;
  for (size_t k = 0; k < tum.size(); ++k) {
    const Eigen::Matrix4d c2w = tum.world_from_cam[k].Matrix();
    const nlohmann::json& m = transforms["frames"][k]["transform_matrix"];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        worst = std::max(worst, std::abs(m[r][c].get<double>() - (c == 1 || c == 2 ? -1 : 1) * c2w(r, c)));
    EXPECT_TRUE(fs::exists(out / transforms["frames"][k]["file_path"].get<std::string>()));
    EXPECT_TRUE(fs::exists(out / transforms["frames"][k]["depth_file_path"].get<std::string>()));
  }
  EXPECT_EQ(worst, 0.0);

  // scene.glb: the Khronos validator finds no error (where node and the validator are installed).
  ASSERT_TRUE(fs::exists(out / "scene.glb"));
  const std::string no_validator = test::GltfValidatorMissing();
  if (no_validator.empty()) {
    const nlohmann::json report = test::ValidateGltf((out / "scene.glb").string());
    EXPECT_EQ(report["issues"]["numErrors"], 0) << report.dump(2);
    EXPECT_EQ(report["issues"]["numWarnings"], 0) << report.dump(2);
  }

  const ColmapModel model = ReadColmapModel((out / "colmap").string());
  EXPECT_EQ(model.images.size(), tum.size());
  EXPECT_GT(model.points3D.size(), 500u);
  if (!HaveColmap()) GTEST_SKIP() << "the colmap program is not installed (scripts/setup.sh installs it)";
  if (!no_validator.empty()) std::printf("glTF validator skipped: %s\n", no_validator.c_str());

  const auto analyzed = RunShell("colmap model_analyzer --path '" + (out / "colmap").string() + "'");
  ASSERT_EQ(analyzed.exit_code, 0) << analyzed.err;
  const std::string log = analyzed.out + analyzed.err;
  EXPECT_EQ(LoggedNumber(log, "Registered images"), static_cast<double>(tum.size())) << log;
  EXPECT_GT(LoggedNumber(log, "Observations"), 0.0) << log;
  EXPECT_GE(LoggedNumber(log, "Mean track length"), 3.0) << log;
  RecordProperty("mean_track_length", std::to_string(LoggedNumber(log, "Mean track length")));

  fs::create_directories(dir.path() / "adjusted");
  const auto adjusted = RunShell("colmap bundle_adjuster --input_path '" + (out / "colmap").string() +
                                 "' --output_path '" + (dir.path() / "adjusted").string() + "'");
  ASSERT_EQ(adjusted.exit_code, 0) << adjusted.err;
  const std::string ba_log = adjusted.out + adjusted.err;
  const double initial = LoggedNumber(ba_log, "Initial cost"), final_cost = LoggedNumber(ba_log, "Final cost");
  ASSERT_TRUE(std::isfinite(initial) && std::isfinite(final_cost)) << ba_log;
  EXPECT_LE(final_cost, initial) << ba_log;
  // COLMAP keeps the points' stored errors; recompute them on both models.
  const double before = MeanReprojectionError(model);
  const double after = MeanReprojectionError(ReadColmapModel((dir.path() / "adjusted").string()));
  EXPECT_LE(after, before + 1e-9) << "before " << before << " px, after " << after << " px";
  RecordProperty("reprojection_error_px", std::to_string(before) + " -> " + std::to_string(after));

  // rrr convert remakes it afterwards, here in COLMAP's binary format.
  const auto converted = RunRrr("convert --in '" + out.string() + "' --to colmap --set colmap_format=binary --out '" +
                                (dir.path() / "binary").string() + "'");
  ASSERT_EQ(converted.exit_code, 0) << converted.err;
  EXPECT_NE(converted.out.find("mean track length"), std::string::npos) << converted.out;
  EXPECT_TRUE(fs::exists(dir.path() / "binary" / "points3D.bin"));
  const auto binary = RunShell("colmap model_analyzer --path '" + (dir.path() / "binary").string() + "'");
  ASSERT_EQ(binary.exit_code, 0) << binary.err;
  EXPECT_EQ(LoggedNumber(binary.out + binary.err, "Observations"), LoggedNumber(log, "Observations"));
}

TEST(CliExport, ConvertNamesWhatAFolderLacks) {
  TempDir dir("rrr_cli_convert_bad");
  const auto r = RunRrr("convert --in '" + dir.path().string() + "' --to colmap");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("camera/: no such folder"), std::string::npos) << r.err;
  const auto bad = RunRrr("convert --in '" + dir.path().string() + "' --to gltf");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--to"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace rrr
