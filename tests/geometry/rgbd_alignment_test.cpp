// Dense RGB-D alignment (rrr/geometry/rgbd_alignment) on frames of the exact synthetic renderer:
// from a wrong initial pose (rotation off by degrees, translation of the wrong length and direction)
// it must reach the true relative pose, and it must report when two frames do not overlap.
#include "rrr/geometry/rgbd_alignment.h"

#include <gtest/gtest.h>

#include "data_loaders/synthetic_scene.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

struct RenderedView {
  std::vector<float> gray, depth;
  PinholeIntrinsics intrinsics;
  int width = 0, height = 0;
  RgbdView View() const { return RgbdView{width, height, gray.data(), depth.data(), intrinsics}; }
};

RenderedView RenderView(const SyntheticScene& scene, int index) {
  const Frame f = scene.Render(index);
  RenderedView v;
  v.width = f.width();
  v.height = f.height();
  v.gray = GrayLevels(f.image.data, v.width, v.height, 3);
  v.depth.assign(f.depth.ptr<float>(), f.depth.ptr<float>() + static_cast<std::size_t>(v.width) * v.height);
  v.intrinsics = f.intrinsics;
  return v;
}

SyntheticSceneOptions SceneOptions(int64_t seed) {
  SyntheticSceneOptions o;
  o.width = 168;
  o.height = 126;
  o.frames = 60;
  o.seed = seed;
  return o;
}

// cam_b_from_cam_a of the scene's true poses.
Rigid3 TrueEdge(const SyntheticScene& scene, int a, int b) { return scene.Pose(b).Inverse() * scene.Pose(a); }

// The network-like starting point: rotation off by `degrees` about a tilted axis, translation
// direction turned by the same rotation and its length times `length_factor`.
Rigid3 Perturbed(const Rigid3& truth, double degrees, double length_factor) {
  const Eigen::Matrix3d off = MatrixFromAxisAngle(RadiansFromDegrees(degrees) * Eigen::Vector3d(0.3, 1.0, -0.5).normalized());
  return Rigid3(off * truth.rotation(), length_factor * (off * truth.translation()));
}

void ExpectClose(const Rigid3& got, const Rigid3& truth, double max_degrees, double max_length_error) {
  EXPECT_LT(DegreesFromRadians(RotationDistance(got.rotation(), truth.rotation())), max_degrees);
  const double length = truth.translation().norm();
  EXPECT_LT((got.translation() - truth.translation()).norm(), max_length_error * length)
      << "translation " << got.translation().transpose() << " against " << truth.translation().transpose();
}

TEST(RgbdAlignment, ReachesTheTruePoseFromAWrongLengthAndRotation) {
  const SyntheticScene scene(SceneOptions(3));
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{{10, 11}, {20, 23}, {41, 40}}) {
    const RenderedView ra = RenderView(scene, a), rb = RenderView(scene, b);
    const Rigid3 truth = TrueEdge(scene, a, b);
    RgbdAlignmentOptions measure_only;
    measure_only.iterations = 0;
    const RgbdAlignment at_truth = AlignRgbd(ra.View(), rb.View(), truth, measure_only);
    for (const double factor : {0.3, 3.0}) {
      SCOPED_TRACE("frames " + std::to_string(a) + " -> " + std::to_string(b) + ", length x" + std::to_string(factor));
      const RgbdAlignment r = AlignRgbd(ra.View(), rb.View(), Perturbed(truth, 3.0, factor));
      ExpectClose(r.target_from_reference, truth, 0.1, 0.05);
      // As much of the reference agrees as at the true pose (the rest is out of view or occluded).
      EXPECT_NEAR(r.overlap, at_truth.overlap, 0.02);
      EXPECT_GT(r.overlap, 0.6);
      EXPECT_GT(r.iterations, 0);
    }
  }
}

TEST(RgbdAlignment, IgnoresPixelsWithoutDepth) {
  const SyntheticScene scene(SceneOptions(5));
  RenderedView ra = RenderView(scene, 7), rb = RenderView(scene, 8);
  // A sensor's holes: no depth in the left third of the reference and in a band of the target.
  for (int v = 0; v < ra.height; ++v) {
    for (int u = 0; u < ra.width / 3; ++u) ra.depth[v * ra.width + u] = 0.0f;
  }
  for (int v = 40; v < 60; ++v) {
    for (int u = 0; u < rb.width; ++u) rb.depth[v * rb.width + u] = std::numeric_limits<float>::quiet_NaN();
  }
  const Rigid3 truth = TrueEdge(scene, 7, 8);
  const RgbdAlignment r = AlignRgbd(ra.View(), rb.View(), Perturbed(truth, 2.0, 2.0));
  // A third of the data gone: within 0.2 degrees and 10 % of the 7 cm baseline.
  ExpectClose(r.target_from_reference, truth, 0.2, 0.1);
}

TEST(RgbdAlignment, ReportsFramesThatDoNotOverlap) {
  // The camera turns 5 degrees a frame: frames 0 and 36 look in opposite directions.
  const SyntheticScene scene(SceneOptions(3));
  const RenderedView ra = RenderView(scene, 0), rb = RenderView(scene, 36);
  const RgbdAlignment r = AlignRgbd(ra.View(), rb.View(), TrueEdge(scene, 0, 1));
  EXPECT_LT(r.overlap, 0.3);
  // An empty view is a programming error, not a result.
  RgbdView empty;
  EXPECT_THROW(AlignRgbd(empty, rb.View(), Rigid3()), std::exception);
}

TEST(RgbdAlignment, BatchesGiveTheSingleResultsOnAnyNumberOfThreads) {
  const SyntheticScene scene(SceneOptions(3));
  std::vector<RenderedView> views;
  for (int k = 0; k < 4; ++k) views.push_back(RenderView(scene, 10 + k));
  std::vector<RgbdAlignmentTask> tasks;
  for (int k = 0; k < 3; ++k) {
    const Rigid3 start = Perturbed(TrueEdge(scene, 10 + k, 13), 2.0, 1.5);
    tasks.push_back({views[k].View(), views[3].View(), LengthStarts(start, RgbdAlignmentOptions())});
  }
  for (const int threads : {1, 2, 5}) {
    const std::vector<RgbdAlignment> batch = AlignRgbdTasks(tasks, threads);
    ASSERT_EQ(batch.size(), tasks.size());
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      const RgbdAlignment one = AlignRgbd(tasks[k].reference, tasks[k].target, tasks[k].starts);
      EXPECT_TRUE(batch[k].target_from_reference.rotation() == one.target_from_reference.rotation()) << threads;
      EXPECT_TRUE(batch[k].target_from_reference.translation() == one.target_from_reference.translation()) << threads;
      EXPECT_EQ(batch[k].overlap, one.overlap);
    }
  }
  EXPECT_TRUE(AlignRgbdTasks({}, 2).empty());
  // A task that throws (no starts) makes the batch throw, after the others are done.
  tasks[1].starts.clear();
  EXPECT_THROW(AlignRgbdTasks(tasks, 2), std::exception);
}

TEST(RgbdAlignment, GrayLevelsOfRgbAndGrey) {
  const unsigned char rgb[6] = {255, 0, 0, 10, 20, 30};
  const std::vector<float> g = GrayLevels(rgb, 2, 1, 3);
  EXPECT_NEAR(g[0], 0.299, 1e-6);
  EXPECT_NEAR(g[1], (0.299 * 10 + 0.587 * 20 + 0.114 * 30) / 255.0, 1e-6);
  const unsigned char grey[2] = {0, 51};
  EXPECT_NEAR(GrayLevels(grey, 2, 1, 1)[1], 0.2, 1e-6);
}

}  // namespace
}  // namespace rrr
