// Tests of data_loaders/synthetic_scene and the frame-folder layout (rrr synth's output): depth is
// geometrically exact (warping test), output is deterministic per seed, files read back through
// the "frame_folder" reader.
#include "data_loaders/synthetic_scene.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "data_loaders/frame_folder.h"
#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/io/npz.h"
#include "rrr/io/trajectory_io.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

struct WarpStats {
  int covisible = 0;
  int agree = 0;
  double Fraction() const { return covisible ? static_cast<double>(agree) / covisible : 0.0; }
};

// Warps frame a's depth into frame b (both as read from disk) using the given poses and
// intrinsics. A pixel counts as co-visible when its 3D point projects inside b, in front of b,
// and the true scene geometry has nothing in front of it as seen from b (not occluded). It
// agrees when b's depth, interpolated bilinearly in inverse depth (exact on planes) at the
// projected position, is within 1% of the warped point's z in b.
WarpStats WarpDepth(const Frame& a, const Frame& b, const Rigid3& pose_a, const Rigid3& pose_b,
                    const SyntheticScene& scene, int frame_b) {
  WarpStats stats;
  const Rigid3 b_from_world = pose_b.Inverse();
  for (int v = 0; v < a.depth.rows; ++v) {
    for (int u = 0; u < a.depth.cols; ++u) {
      const float z = a.depth.at<float>(v, u);
      if (!(z > 0)) continue;
      const Eigen::Vector3d point_world = pose_a * (z * a.intrinsics.Ray(u, v));
      const Eigen::Vector3d in_b = b_from_world * point_world;
      if (in_b.z() <= 1e-6) continue;
      const Eigen::Vector2d uv = b.intrinsics.Project(in_b);
      if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= b.depth.cols - 1.0 && uv.y() <= b.depth.rows - 1.0)) continue;
      const Eigen::Vector3d ray = point_world - pose_b.translation();
      if (scene.CastRay(pose_b.translation(), ray, frame_b) < 1.0 - 1e-4) continue;  // occluded
      ++stats.covisible;
      const int u0 = std::min(static_cast<int>(uv.x()), b.depth.cols - 2),
                v0 = std::min(static_cast<int>(uv.y()), b.depth.rows - 2);
      const double fu = uv.x() - u0, fv = uv.y() - v0;
      double inv = 0;
      bool valid = true;
      for (int dv = 0; dv < 2; ++dv)
        for (int du = 0; du < 2; ++du) {
          const float d = b.depth.at<float>(v0 + dv, u0 + du);
          valid = valid && d > 0;
          inv += (du ? fu : 1 - fu) * (dv ? fv : 1 - fv) / d;
        }
      if (valid && std::abs(1.0 / inv - in_b.z()) <= 0.01 * in_b.z()) ++stats.agree;
    }
  }
  return stats;
}

SyntheticSceneOptions SmallScene(int64_t seed) {
  SyntheticSceneOptions o;
  o.width = 96;
  o.height = 72;
  o.frames = 8;
  o.seed = seed;
  return o;
}

TEST(SyntheticScene, WrittenDepthPosesAndIntrinsicsWarpExactly) {
  testing::TempDir dir;
  const SyntheticSceneOptions options = SmallScene(3);
  ASSERT_EQ(WriteSyntheticSequence(options, dir.Sub("seq")), options.frames);
  // Read back through the registry's frame-folder reader, as a user would.
  DatasetOptions d;
  d.name = "frame_folder";
  d.root = dir.Sub("seq");
  const DatasetPtr dataset = OpenDataset(d);
  ASSERT_EQ(dataset->ListSequences().size(), 1u);
  const SequencePtr seq = dataset->OpenSequence(dataset->ListSequences()[0]);
  ASSERT_EQ(seq->size(), 8u);
  const SyntheticScene scene(options);
  for (auto [i, j] : std::vector<std::pair<int, int>>{{0, 1}, {0, 3}, {2, 5}, {7, 6}}) {
    const Frame a = seq->LoadFrame(i), b = seq->LoadFrame(j);
    const WarpStats s = WarpDepth(a, b, a.world_from_cam, b.world_from_cam, scene, j);
    EXPECT_GT(s.covisible, 0.2 * a.depth.total()) << i << "->" << j;
    EXPECT_GE(s.Fraction(), 0.95) << i << "->" << j << ": " << s.agree << " of " << s.covisible;
    RecordProperty("warp_" + std::to_string(i) + "_" + std::to_string(j), std::to_string(s.Fraction()));
    std::printf("warp %d->%d: %.4f of %d co-visible pixels within 1%%\n", i, j, s.Fraction(), s.covisible);
    // Negative control: reading the pose as w2c (the classic loader bug) must fail the check.
    const WarpStats wrong = WarpDepth(a, b, a.world_from_cam.Inverse(), b.world_from_cam.Inverse(), scene, j);
    EXPECT_LT(wrong.Fraction(), 0.5) << "inverted poses agree too well";
  }
  // The camera really rotates and translates along the path.
  const Rigid3 rel = RelativePose(seq->record(0).world_from_cam, seq->record(7).world_from_cam);
  EXPECT_GT(rel.translation().norm(), 0.3);
  EXPECT_GT(Eigen::AngleAxisd(rel.rotation()).angle(), 0.3);
}

TEST(SyntheticScene, FilesMatchTheRendererAndTheLayout) {
  testing::TempDir dir;
  const SyntheticSceneOptions options = SmallScene(11);
  WriteSyntheticSequence(options, dir.path().string());
  const SyntheticScene scene(options);
  const SequencePtr seq = OpenFrameFolder(dir.path().string());
  const Frame rendered = scene.Render(4), read = seq->LoadFrame(4);
  EXPECT_EQ(cv::norm(rendered.image, read.image, cv::NORM_INF), 0.0);  // PNG is lossless
  EXPECT_EQ(cv::norm(rendered.depth, read.depth, cv::NORM_INF), 0.0);  // float32 npy is exact
  EXPECT_TRUE(read.world_from_cam.Matrix().isApprox(scene.Pose(4).Matrix(), 1e-6));
  EXPECT_NEAR(read.intrinsics.fx, scene.Intrinsics().fx, 1e-4);
  EXPECT_NEAR(read.intrinsics.cx, (options.width - 1) / 2.0, 1e-6);
  // camera/NNNNNN.npz holds exactly `pose` 4x4 and `intrinsics` 3x3 float32.
  const auto npz = ReadNpz(dir.Sub("camera/000004.npz"));
  ASSERT_EQ(npz.size(), 2u);
  EXPECT_EQ(npz.at("pose").shape, (std::vector<int64_t>{4, 4}));
  EXPECT_EQ(npz.at("pose").dtype, "<f4");
  EXPECT_EQ(npz.at("intrinsics").shape, (std::vector<int64_t>{3, 3}));
  // trajectory.tum matches the poses.
  const Trajectory t = ReadTumTrajectory(dir.Sub("trajectory.tum"));
  ASSERT_EQ(t.size(), 8u);
  EXPECT_NEAR((t.world_from_cam[4].translation() - scene.Pose(4).translation()).norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(t.timestamps[4], 0.4);
  // A depth map: positive everywhere inside the closed room, and bounded by the room's diagonal.
  double lo, hi;
  cv::minMaxLoc(read.depth, &lo, &hi);
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 2 * std::sqrt(2.0) * options.room_half_size + 3.0);
}

TEST(SyntheticScene, DeterministicPerSeed) {
  const SyntheticScene a(SmallScene(5)), b(SmallScene(5)), c(SmallScene(6));
  const Frame fa = a.Render(2), fb = b.Render(2), fc = c.Render(2);
  EXPECT_EQ(cv::norm(fa.image, fb.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.depth, fb.depth, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa.depth, fc.depth, cv::NORM_INF), 0.1);
  EXPECT_FALSE(a.Pose(2).Matrix().isApprox(c.Pose(2).Matrix()));
}

TEST(SyntheticScene, MovingObjectsAndDistractors) {
  SyntheticSceneOptions o = SmallScene(2);
  o.static_objects = 0;
  o.moving_objects = 3;
  o.distractor_every = 4;
  o.frames = 8;
  const SequencePtr seq = MakeSyntheticSequence(o);
  EXPECT_TRUE(seq->info().dynamic);
  int moving_pixels = 0;
  std::vector<cv::Mat> masks;
  for (int i = 0; i < 8; ++i) {
    const Frame f = seq->LoadFrame(i);
    EXPECT_EQ(f.distractor, i == 3 || i == 7) << i;
    EXPECT_EQ(seq->record(i).distractor, f.distractor);
    if (!f.distractor) {
      moving_pixels += cv::countNonZero(f.dynamic_mask);
      masks.push_back(f.dynamic_mask);
    }
  }
  EXPECT_GT(moving_pixels, 0);
  // A distractor frame shows another room: its depth differs from the scene's at the same pose.
  SyntheticSceneOptions no_distractor = o;
  no_distractor.distractor_every = 0;
  const SyntheticScene plain(no_distractor);
  EXPECT_GT(cv::norm(plain.Render(3).depth, seq->LoadFrame(3).depth, cv::NORM_INF), 0.1);
}

// A reversed scene is the forward one played backwards: frame i is forward frame N-1-i (pose,
// image, depth, moving objects and distractor flag), through the dataset's reverse=1 too.
TEST(SyntheticScene, ReversedSceneIsTheForwardOnePlayedBackwards) {
  SyntheticSceneOptions o = SmallScene(3);
  o.moving_objects = 2;
  o.distractor_every = 3;
  o.frames = 7;
  SyntheticSceneOptions r = o;
  r.reverse = true;
  const SyntheticScene forward(o), backward(r);
  for (int i = 0; i < o.frames; ++i) {
    const Frame f = forward.Render(o.frames - 1 - i), b = backward.Render(i);
    EXPECT_TRUE(f.world_from_cam.Matrix().isApprox(b.world_from_cam.Matrix(), 1e-12)) << i;
    EXPECT_EQ(cv::norm(f.image, b.image, cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(cv::norm(f.depth, b.depth, cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(cv::norm(f.dynamic_mask, b.dynamic_mask, cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(f.distractor, b.distractor) << i;
  }
  EXPECT_FALSE(forward.Pose(1).Matrix().isApprox(backward.Pose(1).Matrix()));
  DatasetOptions d;
  d.name = "synthetic";
  d.params = {"scenes=1", "frames=5", "width=32", "height=24", "reverse=1"};
  const SequencePtr seq = OpenDataset(d)->OpenSequence("scene_000");
  SyntheticSceneOptions small;
  small.frames = 5;
  small.width = 32;
  small.height = 24;
  EXPECT_TRUE(seq->LoadFrame(0).world_from_cam.Matrix().isApprox(SyntheticScene(small).Pose(4).Matrix(), 1e-12));
  d.params = {"reverse=2"};
  EXPECT_THROW(OpenDataset(d), InputError);
}

TEST(SyntheticScene, RegistryDatasetAndOptionChecks) {
  DatasetOptions d;
  d.name = "synthetic";
  d.params = {"scenes=3", "frames=5", "width=32", "height=24"};
  const DatasetPtr ds = OpenDataset(d);
  EXPECT_EQ(ds->ListSequences(), (std::vector<std::string>{"scene_000", "scene_001", "scene_002"}));
  const SequencePtr seq = ds->OpenSequence("scene_002");
  EXPECT_EQ(seq->size(), 5u);
  EXPECT_EQ(seq->LoadFrame(0).image.cols, 32);
  d.params = {"frames=abc"};
  EXPECT_THROW(OpenDataset(d), InputError);
  d.params = {"width=2"};
  EXPECT_THROW(OpenDataset(d), InputError);
  SyntheticSceneOptions bad;
  bad.room_half_size = 1.0;
  EXPECT_THROW(SyntheticScene{bad}, InputError);
}

}  // namespace
}  // namespace rrr
