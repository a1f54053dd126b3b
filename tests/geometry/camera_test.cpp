#include "rrr/geometry/camera.h"

#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "test_util.h"

namespace rrr {
namespace {

const PinholeIntrinsics kCamera{500.0, 480.0, 320.0, 240.0};

TEST(Pinhole, ProjectInvertsRay) {
  const Eigen::Vector3d p = kCamera.Ray(100.0, 50.0) * 3.0;
  const Eigen::Vector2d uv = kCamera.Project(p);
  EXPECT_NEAR(uv.x(), 100.0, 1e-12);
  EXPECT_NEAR(uv.y(), 50.0, 1e-12);
  EXPECT_EQ(PinholeIntrinsics::FromMatrix(kCamera.Matrix()).fy, 480.0);
}

TEST(Pinhole, ScaledAndCropped) {
  const PinholeIntrinsics s = kCamera.Scaled(0.5, 0.25).Cropped(10.0, 20.0);
  EXPECT_EQ(s.fx, 250.0);
  EXPECT_EQ(s.fy, 120.0);
  EXPECT_EQ(s.cx, 150.0);
  EXPECT_EQ(s.cy, 40.0);
  EXPECT_THROW((PinholeIntrinsics{0.0, 1.0, 0.0, 0.0}.Check("k.txt")), InputError);
  EXPECT_THROW((PinholeIntrinsics{1.0, 1.0, NAN, 0.0}.Check("k.txt")), InputError);
}

// A plane z = 2 + 0.1 x seen by the camera: unprojection of its exact depth map must land on it.
TEST(Unproject, SyntheticPlaneZDepthAndRayDistance) {
  const int h = 48, w = 64;
  const PinholeIntrinsics k{60.0, 60.0, 32.0, 24.0};
  std::vector<float> z_depth(h * w), ray_distance(h * w);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray = k.Ray(u, v);
      const double z = 2.0 / (1.0 - 0.1 * ray.x());  // z = 2 + 0.1 * (ray.x * z)
      z_depth[v * w + u] = static_cast<float>(z);
      ray_distance[v * w + u] = static_cast<float>(z * ray.norm());
    }
  }
  z_depth[5] = 0.0f;  // invalid pixels are skipped
  z_depth[6] = NAN;
  std::vector<int> indices;
  const auto points = UnprojectDepth(z_depth.data(), h, w, k, DepthKind::kZDepth, nullptr, 0.0, &indices);
  ASSERT_EQ(points.size(), static_cast<std::size_t>(h * w - 2));
  EXPECT_EQ(indices[5], 7);
  for (const auto& p : points) EXPECT_NEAR(p.z(), 2.0 + 0.1 * p.x(), 1e-5);
  const auto from_rays = UnprojectDepth(ray_distance.data(), h, w, k, DepthKind::kRayDistance);
  ASSERT_EQ(from_rays.size(), static_cast<std::size_t>(h * w));
  for (const auto& p : from_rays) EXPECT_NEAR(p.z(), 2.0 + 0.1 * p.x(), 1e-5);
  EXPECT_NEAR(ZDepthFromRayDistance(ray_distance[100], k, 100 % w, 100 / w), z_depth[100], 1e-5);
}

TEST(Unproject, WorldPointsAndPixelCentres) {
  const PinholeIntrinsics k{10.0, 10.0, 1.0, 1.0};
  const float depth[4] = {1.0f, 1.0f, 1.0f, 1.0f};
  const Rigid3 world_from_cam(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 5));
  const auto points = UnprojectDepth(depth, 2, 2, k, DepthKind::kZDepth, &world_from_cam, 0.5);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_NEAR(points[3].x(), 0.05, 1e-12);  // pixel (1,1) centre at (1.5 - 1) / 10
  EXPECT_NEAR(points[3].z(), 6.0, 1e-12);
}

}  // namespace
}  // namespace rrr
