// scene.glb of an output folder in the true formats: the GLB container read back byte by byte (header,
// chunk lengths, accessor counts and bounds, the root's turn to y up), and the Khronos glTF validator
// (node + the npm package setup installs in tools/npm/) reporting no error; skipped, saying so, where
// node or the validator is absent.
#include "rrr/export/gltf_scene.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "rrr/core/file_util.h"
#include "rrr/geometry/trajectory.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/ply.h"
#include "rrr/io/trajectory_io.h"
#include "tests/common/temp_dir.h"
#include "tests/export/gltf_validator.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

uint32_t U32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

// Three cameras along x looking along +z at a point cloud, written as rrr reconstruct writes them.
void WriteCamerasAndPoints(const fs::path& dir) {
  fs::create_directories(dir / "camera");
  Trajectory trajectory;
  for (int k = 0; k < 3; ++k) {
    const Rigid3 pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.5 * k, 0, 0));
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.npz", k);
    WriteCameraFile((dir / "camera" / name).string(), pose, PinholeIntrinsics{50, 50, 32, 24});
    trajectory.timestamps.push_back(k);
    trajectory.world_from_cam.push_back(pose);
  }
  WriteTumTrajectory((dir / "trajectory.tum").string(), trajectory);
  PlyStreamWriter ply((dir / "points.ply").string(), true, true);
  for (int i = 0; i < 1000; ++i)
    ply.Add(Eigen::Vector3d(0.001 * i, -0.5, 3.0), {static_cast<uint8_t>(i % 256), 10, 20}, 1.0f);
  ply.Finish();
  WriteFileAtomic((dir / "keyframes.json").string(),
                  R"({"events": [{"frame": 0, "type": "frame", "output": 0}, {"frame": 0, "type": "admission"},
                     {"frame": 1, "type": "frame", "output": 1}, {"frame": 2, "type": "frame", "output": 2}],
                     "segments": [], "final_keyframes": [0]})");
}

TEST(GltfScene, ContainerHoldsPointsFrustumsAndTrajectoryTurnedToYUp) {
  testing::TempDir dir("rrr_glb");
  WriteCamerasAndPoints(dir.path());
  GltfSceneOptions o;
  o.max_points = 400;
  const std::string path = (dir.path() / "scene.glb").string();
  const GltfSceneSummary s = ExportGltfScene(OutputFolder(dir.path().string()), path, o);
  EXPECT_EQ(s.points, 400);
  EXPECT_EQ(s.frustums, 3);
  const std::string bytes = ReadFileToString(path);
  ASSERT_EQ(static_cast<int64_t>(bytes.size()), s.bytes);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(U32(bytes, 4), 2u);
  EXPECT_EQ(U32(bytes, 8), bytes.size());
  const uint32_t json_length = U32(bytes, 12);
  EXPECT_EQ(U32(bytes, 16), 0x4E4F534Au);
  EXPECT_EQ(json_length % 4, 0u);
  const nlohmann::json j = nlohmann::json::parse(bytes.substr(20, json_length));
  EXPECT_EQ(U32(bytes, 20 + json_length + 4), 0x004E4942u);
  EXPECT_EQ(U32(bytes, 20 + json_length), j["buffers"][0]["byteLength"].get<uint32_t>());
  ASSERT_EQ(j["meshes"].size(), 3u);
  EXPECT_EQ(j["meshes"][0]["name"], "points");
  EXPECT_EQ(j["accessors"][0]["count"], 400);
  EXPECT_EQ(j["meshes"][1]["primitives"][0]["mode"], 1);  // LINES
  EXPECT_EQ(j["accessors"][2]["count"], 3 * 16);          // 8 segments per frustum
  EXPECT_EQ(j["meshes"][2]["primitives"][0]["mode"], 3);  // LINE_STRIP
  EXPECT_EQ(j["accessors"][4]["count"], 3);
  EXPECT_DOUBLE_EQ(j["accessors"][4]["max"][0].get<double>(), 1.0);  // the last camera centre, x
  const nlohmann::json& root = j["nodes"][j["scenes"][0]["nodes"][0].get<int>()];
  EXPECT_EQ(root["rotation"], nlohmann::json::array({1.0, 0.0, 0.0, 0.0}));  // 180 degrees about x
  // The keyframe's frustum is green, the others blue (COLOR_0 of the first vertex of each frustum).
  const size_t bin = 20 + json_length + 8;
  const size_t colours = bin + j["bufferViews"][3]["byteOffset"].get<size_t>();
  EXPECT_EQ(static_cast<uint8_t>(bytes[colours + 1]), 170);
  EXPECT_EQ(static_cast<uint8_t>(bytes[colours + 16 * 4 + 2]), 200);
}

TEST(GltfScene, KhronosValidatorReportsNoErrors) {
  const std::string skip = test::GltfValidatorMissing();
  if (!skip.empty()) GTEST_SKIP() << skip;
  testing::TempDir dir("rrr_glb_valid");
  WriteCamerasAndPoints(dir.path());
  const std::string path = (dir.path() / "scene.glb").string();
  ExportGltfScene(OutputFolder(dir.path().string()), path);
  const nlohmann::json report = test::ValidateGltf(path);
  EXPECT_EQ(report["issues"]["numErrors"], 0) << report.dump(2);
  EXPECT_EQ(report["issues"]["numWarnings"], 0) << report.dump(2);
}

}  // namespace
}  // namespace rrr
