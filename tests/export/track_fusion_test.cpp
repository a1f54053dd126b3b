// Track fusion on the analytic plane scene (plane_scene.h): exact tracks, their lengths, the window
// across an inconsistent frame, occlusion, the point budget, and the options' checks.
#include "rrr/export/track_fusion.h"

#include <gtest/gtest.h>

#include <string>

#include "rrr/core/error.h"
#include "tests/export/plane_scene.h"

namespace rrr {
namespace {

using test::PlaneScene;

std::vector<std::string> Names(int n) {
  std::vector<std::string> names;
  for (int k = 0; k < n; ++k) names.push_back(std::to_string(k) + ".png");
  return names;
}

// The point whose first observation is frame 0's pixel (u, v), or nullptr.
const ColmapPoint3D* PointSeededAt(const ColmapModel& model, int u, int v) {
  for (const auto& [id, p] : model.points3D) {
    const auto& [image, index] = p.track.front();
    const ColmapPoint2D& kp = model.images.at(image).points2D.at(static_cast<size_t>(index));
    if (image == 1 && kp.x == u + 0.5 && kp.y == v + 0.5) return &p;
  }
  return nullptr;
}

TEST(TrackFusion, PlaneSeenFromATranslatingCameraGivesExactTracks) {
  const PlaneScene scene(10);
  TrackFusionOptions o;
  o.confidence_quantile = 0.0;
  TrackFusion fusion(o);
  for (int k = 0; k < 10; ++k) fusion.AddFrame(scene.Frame(k));
  TrackFusionSummary s;
  const ColmapModel model = fusion.Finish(Names(10), &s);
  ASSERT_EQ(model.images.size(), 10u);
  ASSERT_GT(s.points, 100);
  EXPECT_EQ(s.points, static_cast<int64_t>(model.points3D.size()));
  EXPECT_LT(s.mean_reprojection_error, 1e-5);  // float32 observations
  EXPECT_EQ(s.dropped_observations, 0);
  // Cameras in COLMAP's pixel-centre convention.
  EXPECT_EQ(model.cameras.at(3).params, (std::vector<double>{100, 100, 32.5, 24.5}));
  EXPECT_EQ(model.cameras.at(3).width, 64);
  EXPECT_EQ(model.images.at(3).name, "2.png");
  EXPECT_LT(
      (model.images.at(3).CamFromWorld().Matrix() - scene.world_from_cam[2].Inverse().Matrix()).cwiseAbs().maxCoeff(),
      1e-12);
  int64_t observations = 0;
  for (const auto& [id, p] : model.points3D) {
    EXPECT_NEAR(p.xyz.z(), 4.0, 1e-6);  // on the plane
    EXPECT_LT(p.error, 1e-5);
    EXPECT_GE(p.track.size(), 3u);
    int previous = 0;
    for (const auto& [image, index] : p.track) {
      EXPECT_GT(image, previous);  // one observation per image, in frame order
      previous = image;
      const ColmapPoint2D& kp = model.images.at(image).points2D.at(static_cast<size_t>(index));
      EXPECT_EQ(kp.point3D_id, id);
      ++observations;
    }
  }
  EXPECT_EQ(observations, s.observations);
  // Frame 0's seed of cell (8, 0) sits at pixel (34, 2); it moves 2 pixels left per frame and stays in view.
  const ColmapPoint3D* p = PointSeededAt(model, 34, 2);
  ASSERT_NE(p, nullptr);
  ASSERT_EQ(p->track.size(), 10u);
  for (int k = 0; k < 10; ++k) {
    const auto& [image, index] = p->track[static_cast<size_t>(k)];
    EXPECT_EQ(image, k + 1);
    const ColmapPoint2D& kp = model.images.at(image).points2D.at(static_cast<size_t>(index));
    EXPECT_EQ(kp.x, 34 - 2 * k + 0.5);
    EXPECT_EQ(kp.y, 2.5);
  }
  EXPECT_NEAR(p->xyz.x(), (34 - 32) / 100.0 * 4.0, 1e-6);
  EXPECT_EQ(p->rgb, (std::array<uint8_t, 3>{68, 10, 7}));
  // A seed near the left edge leaves the view: pixel (2, 2) is seen in frames 0 and 1 only (u = 2, 0).
  EXPECT_EQ(PointSeededAt(model, 2, 2), nullptr);  // 2 observations < min_track_length 3
}

TEST(TrackFusion, TracksSpanAFrameWhoseDepthDisagreesWithinTheWindow) {
  PlaneScene scene(10);
  for (float& d : scene.depth[5]) d *= 1.1f;  // 10 % off: no track goes through frame 5
  for (int window : {1, 8}) {
    TrackFusionOptions o;
    o.confidence_quantile = 0.0;
    o.window = window;
    TrackFusion fusion(o);
    for (int k = 0; k < 10; ++k) fusion.AddFrame(scene.Frame(k));
    const ColmapModel model = fusion.Finish(Names(10));
    const ColmapPoint3D* p = PointSeededAt(model, 34, 2);
    ASSERT_NE(p, nullptr) << "window " << window;
    // Window 1: the track ends at frame 4. Window 8: it skips frame 5 and goes on in 6..9.
    EXPECT_EQ(p->track.size(), window == 1 ? 5u : 9u) << "window " << window;
    for (const auto& [image, index] : p->track) EXPECT_NE(image, 6) << "frame 5 (image 6) holds a wrong depth";
    EXPECT_LT(p->error, 1e-5);
  }
}

TEST(TrackFusion, AnOccluderEndsTheTracksBehindIt) {
  PlaneScene scene(6);
  // Frames 3..5: a box at depth 2 covers the right half of the image.
  for (int k = 3; k < 6; ++k) {
    for (int v = 0; v < scene.height; ++v)
      for (int u = scene.width / 2; u < scene.width; ++u)
        scene.depth[static_cast<size_t>(k)][static_cast<size_t>(v * scene.width + u)] = 2.0f;
  }
  TrackFusionOptions o;
  o.confidence_quantile = 0.0;
  TrackFusion fusion(o);
  for (int k = 0; k < 6; ++k) fusion.AddFrame(scene.Frame(k));
  const ColmapModel model = fusion.Finish(Names(6));
  // The plane point seeded at (62, 2) lands at u = 56, 54, 52 in frames 3..5: behind the box.
  const ColmapPoint3D* hidden = PointSeededAt(model, 62, 2);
  ASSERT_NE(hidden, nullptr);
  EXPECT_EQ(hidden->track.size(), 3u);
  // Points on the box itself are near, at depth 2.
  bool box_point = false;
  for (const auto& [id, p] : model.points3D) box_point = box_point || std::abs(p.xyz.z() - 2.0) < 1e-6;
  EXPECT_TRUE(box_point);
}

TEST(TrackFusion, ThePointBudgetKeepsTheLongestTracks) {
  const PlaneScene scene(10);
  TrackFusionOptions o;
  o.confidence_quantile = 0.0;
  o.max_points = 20;
  TrackFusion fusion(o);
  for (int k = 0; k < 10; ++k) fusion.AddFrame(scene.Frame(k));
  TrackFusionSummary s;
  const ColmapModel model = fusion.Finish(Names(10), &s);
  ASSERT_EQ(model.points3D.size(), 20u);
  EXPECT_GT(s.dropped_budget, 0);
  for (const auto& [id, p] : model.points3D) EXPECT_EQ(p.track.size(), 10u);
  // Point ids 1..20; every image lists exactly the keypoints of kept points.
  int64_t keypoints = 0;
  for (const auto& [id, image] : model.images) keypoints += static_cast<int64_t>(image.points2D.size());
  EXPECT_EQ(keypoints, 200);
}

TEST(TrackFusion, LowConfidencePixelsAreNotUsed) {
  PlaneScene scene(4);
  // The top half of every frame has the lower confidence; the 0.6 quantile is the higher one.
  for (auto& c : scene.confidence)
    for (int p = 0; p < scene.width * scene.height / 2; ++p) c[static_cast<size_t>(p)] = 1.0f;
  TrackFusionOptions o;
  o.confidence_quantile = 0.6;
  TrackFusion fusion(o);
  for (int k = 0; k < 4; ++k) fusion.AddFrame(scene.Frame(k));
  const ColmapModel model = fusion.Finish(Names(4));
  ASSERT_FALSE(model.points3D.empty());
  for (const auto& [id, image] : model.images)
    for (const ColmapPoint2D& kp : image.points2D) EXPECT_GE(kp.y, scene.height / 2);
}

TEST(TrackFusion, OptionsOutOfRangeNameTheField) {
  TrackFusionOptions o;
  o.window = 0;
  try {
    o.Check("output.colmap_tracks.");
    FAIL() << "window 0 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "output.colmap_tracks.window");
  }
  o = {};
  o.depth_tolerance = -1;
  EXPECT_THROW(TrackFusion{o}, InputError);
  o = {};
  o.confidence_quantile = 1.0;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace rrr
