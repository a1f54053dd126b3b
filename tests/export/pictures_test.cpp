// The pictures: the colour map's ends on analytic depth and confidence maps, invalid pixels black,
// and trajectory.png drawn from an output folder's trajectory.tum and keyframes.json, with the
// keyframe, rejection and ground-truth marks present.
#include "rrr/export/pictures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "rrr/core/file_util.h"
#include "rrr/io/image_io.h"
#include "rrr/io/trajectory_io.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

// viridis at 0 and 1 (matplotlib's table, as OpenCV's COLORMAP_VIRIDIS holds it), RGB.
const std::array<int, 3> kDark = {68, 1, 84}, kBright = {253, 231, 37};

std::array<int, 3> Pixel(const Image8& image, int u, int v) {
  const uint8_t* p = image.Row(v) + u * 3;
  return {p[0], p[1], p[2]};
}

void ExpectNear(const std::array<int, 3>& got, const std::array<int, 3>& want) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[static_cast<size_t>(c)], want[static_cast<size_t>(c)], 2) << "channel " << c;
}

TEST(Pictures, DepthIsInverseDepthBetweenItsPercentilesNearBright) {
  const int w = 10, h = 4;
  std::vector<float> depth(w * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) depth[v * w + u] = u < 5 ? 1.0f : 4.0f;  // near left, far right
  depth[0] = 0.0f;                                                       // invalid
  depth[1] = std::nanf("");
  const Image8 picture = DepthPicture(depth.data(), w, h);
  ASSERT_EQ(picture.width, w);
  ExpectNear(Pixel(picture, 0, 0), {0, 0, 0});
  ExpectNear(Pixel(picture, 1, 0), {0, 0, 0});
  ExpectNear(Pixel(picture, 2, 1), kBright);
  ExpectNear(Pixel(picture, 8, 1), kDark);
}

TEST(Pictures, ConfidenceIsLogConfidenceFromOne) {
  const int w = 8, h = 2;
  std::vector<float> conf(w * h, 1.0f);
  for (int u = 4; u < w; ++u) conf[u] = conf[w + u] = 50.0f;
  const Image8 picture = ConfidencePicture(conf.data(), w, h);
  ExpectNear(Pixel(picture, 0, 0), kDark);
  ExpectNear(Pixel(picture, 7, 1), kBright);
}

TEST(Pictures, TrajectoryPictureMarksKeyframesRejectionsAndGroundTruth) {
  testing::TempDir dir("rrr_pictures");
  Trajectory est, gt;
  for (int k = 0; k < 20; ++k) {
    if (k == 7) continue;  // rejected
    const double a = 0.1 * k;
    est.timestamps.push_back(k);
    est.world_from_cam.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(std::cos(a), 0.1 * a, std::sin(a)));
  }
  for (int k = 0; k < 20; ++k) {
    const double a = 0.1 * k;
    gt.timestamps.push_back(k);
    gt.world_from_cam.emplace_back(Eigen::Matrix3d::Identity(), 2.0 * Eigen::Vector3d(std::cos(a), 0.0, std::sin(a)));
  }
  WriteTumTrajectory((dir.path() / "trajectory.tum").string(), est);
  // keyframes.json as the writer lays it out: a "frame" event (with its output index) per accepted
  // frame, admissions of frames 0 and 12, the rejection of frame 7.
  nlohmann::json events = nlohmann::json::array();
  int64_t output = 0;
  for (int k = 0; k < 20; ++k) {
    if (k == 7) {
      events.push_back({{"frame", k}, {"type", "rejection"}, {"score", 0.1}});
      continue;
    }
    events.push_back({{"frame", k}, {"type", "frame"}, {"output", output++}});
    if (k == 0 || k == 12) events.push_back({{"frame", k}, {"type", "admission"}, {"forced", false}});
  }
  WriteFileAtomic(
      (dir.path() / "keyframes.json").string(),
      nlohmann::json({{"events", events}, {"segments", nlohmann::json::array()}, {"final_keyframes", {0, 12}}}).dump());
  const std::string path = (dir.path() / "trajectory.png").string();
  ExportTrajectoryPicture(dir.path().string(), path, &gt);
  const Image8 picture = ReadImageRgb8(path);
  EXPECT_EQ(picture.width, 1280);
  int green = 0, red = 0, grey = 0, blue = 0;
  for (int v = 70; v < picture.height; ++v) {  // below the legend
    for (int u = 0; u < picture.width; ++u) {
      const auto [r, g, b] = Pixel(picture, u, v);
      green += g > 140 && r < 80 && b < 80;
      red += r > 200 && g < 60 && b < 60;
      grey += std::abs(r - g) < 6 && std::abs(g - b) < 6 && r > 120 && r < 190;
      blue += b > 160 && r < 40;
    }
  }
  EXPECT_GT(green, 50);
  EXPECT_GT(red, 10);
  EXPECT_GT(grey, 50);
  EXPECT_GT(blue, 100);
}

}  // namespace
}  // namespace rrr
