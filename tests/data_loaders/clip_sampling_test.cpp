// Tests of clip sampling, view preprocessing, scene normalisation and the prefetcher
// (data_loaders/{clip_sampler,view_preprocess,clip_prefetcher}).
#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "data_loaders/clip_prefetcher.h"
#include "data_loaders/clip_sampler.h"
#include "data_loaders/synthetic_scene.h"
#include "data_loaders/view_preprocess.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

// A sequence of n records with poses along x; a 90-degree turn after frame `jump` (if >= 0).
SequencePtr PosedSequence(int n, int jump = -1) {
  std::vector<FrameRecord> records(n);
  for (int i = 0; i < n; ++i) {
    records[i].has_pose = true;
    const double yaw = (jump >= 0 && i > jump) ? 1.5707963 : 0.0;
    records[i].world_from_cam =
        Rigid3(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(0.1 * i, 0, 0));
  }
  return std::make_shared<Sequence>(SequenceInfo{"toy", "s" + std::to_string(n)}, records,
                                    [](const FrameRecord&) { return Frame(); });
}

TEST(ClipSampler, OrderedClipsWithinBoundsAndStrides) {
  ClipSamplerOptions o;
  o.min_views = 4;
  o.max_views = 8;
  o.strides = {1, 3};
  const ClipSampler sampler({PosedSequence(100), PosedSequence(37), PosedSequence(3)}, o);
  const auto clips = sampler.Clips(0);
  ASSERT_GT(clips.size(), 10u);
  std::set<std::size_t> seqs;
  for (const ClipRef& c : clips) {
    seqs.insert(c.sequence);
    ASSERT_GE(c.frames.size(), 4u);
    ASSERT_LE(c.frames.size(), 8u);
    const std::size_t stride = c.frames[1] - c.frames[0];
    EXPECT_TRUE(stride == 1 || stride == 2 || stride == 3) << stride;  // 3 may shrink to fit the end
    for (std::size_t i = 1; i < c.frames.size(); ++i) EXPECT_EQ(c.frames[i] - c.frames[i - 1], stride);
    EXPECT_LT(c.frames.back(), sampler.sequences()[c.sequence]->size());
  }
  EXPECT_EQ(seqs.count(2), 0u);  // 3 frames: shorter than min_views
  EXPECT_EQ(seqs.size(), 2u);
}

TEST(ClipSampler, DeterministicPerSeedAndEpochAndShardedByRank) {
  ClipSamplerOptions o;
  o.seed = 7;
  const std::vector<SequencePtr> seqs = {PosedSequence(200), PosedSequence(150)};
  const ClipSampler a(seqs, o), b(seqs, o);
  auto key = [](const std::vector<ClipRef>& clips) {
    std::vector<std::vector<std::size_t>> k;
    for (const ClipRef& c : clips) {
      k.push_back(c.frames);
      k.back().push_back(1000 + c.sequence);
    }
    return k;
  };
  EXPECT_EQ(key(a.Clips(3)), key(b.Clips(3)));
  EXPECT_NE(key(a.Clips(3)), key(a.Clips(4)));
  o.world_size = 2;
  o.rank = 0;
  const auto r0 = ClipSampler(seqs, o).Clips(3);
  o.rank = 1;
  const auto r1 = ClipSampler(seqs, o).Clips(3);
  EXPECT_EQ(r0.size(), r1.size());
  const auto all = key(a.Clips(3));
  std::set<std::vector<std::size_t>> seen;
  for (const auto& k : key(r0)) seen.insert(k);
  for (const auto& k : key(r1)) EXPECT_TRUE(seen.insert(k).second) << "clip on both ranks";
  for (const auto& k : seen) EXPECT_NE(std::find(all.begin(), all.end(), k), all.end());
  EXPECT_GE(seen.size() + 1, all.size());  // at most one clip dropped to even out the ranks
}

TEST(ClipSampler, DynamicBatchesRespectTheFrameBudget) {
  ClipSamplerOptions o;
  o.frames_per_batch = 40;
  const ClipSampler s({PosedSequence(300)}, o);
  std::size_t clips = 0;
  for (const ClipBatch& b : s.Batches(0)) {
    int frames = 0;
    for (const ClipRef& c : b) frames += static_cast<int>(c.frames.size());
    EXPECT_LE(frames, 40);
    EXPECT_GE(b.size(), 1u);
    clips += b.size();
  }
  EXPECT_EQ(clips, s.Clips(0).size());
  o.frames_per_batch = 16;  // below max_views
  EXPECT_THROW(ClipSampler({PosedSequence(10)}, o), InputError);
}

TEST(ClipSampler, OverlapCriterionCutsAtCameraJumps) {
  ClipSamplerOptions o;
  o.strides = {1};
  o.max_view_angle_degrees = 30;
  const ClipSampler s({PosedSequence(60, 29)}, o);
  for (int epoch = 0; epoch < 5; ++epoch) {
    for (const ClipRef& c : s.Clips(epoch)) {
      const bool before = c.frames.front() <= 29, after = c.frames.back() >= 30;
      EXPECT_FALSE(before && after) << "clip " << c.frames.front() << ".." << c.frames.back() << " crosses the jump";
    }
  }
}

TEST(ClipSampler, ReverseProbabilityPlaysClipsBackwards) {
  ClipSamplerOptions o;
  o.seed = 4;
  const std::vector<SequencePtr> seqs = {PosedSequence(120), PosedSequence(80)};
  const std::vector<ClipRef> forward = ClipSampler(seqs, o).Clips(0);
  o.reverse_probability = 1.0;
  const std::vector<ClipRef> backward = ClipSampler(seqs, o).Clips(1);
  ASSERT_FALSE(backward.empty());
  for (const ClipRef& c : backward) EXPECT_GT(c.frames.front(), c.frames.back());
  o.reverse_probability = 0.5;
  const std::vector<ClipRef> mixed = ClipSampler(seqs, o).Clips(0), again = ClipSampler(seqs, o).Clips(0);
  int reversed = 0;
  for (std::size_t i = 0; i < mixed.size(); ++i) {
    EXPECT_EQ(mixed[i].frames, again[i].frames);
    reversed += mixed[i].frames.front() > mixed[i].frames.back() ? 1 : 0;
  }
  EXPECT_GT(reversed, static_cast<int>(mixed.size()) / 5);
  EXPECT_LT(reversed, static_cast<int>(mixed.size()) * 4 / 5);
  // Off (the default): every clip in time order.
  for (const ClipRef& c : forward) EXPECT_LT(c.frames.front(), c.frames.back());
  o.reverse_probability = 1.5;
  EXPECT_THROW(o.Check(), InputError);
}

// Stream-shaped clips: a far first frame, 1..max_gap frames before the clip in clip order (after it in
// time when reversed), then the clip's frames at their stride; off, nothing changes.
TEST(ClipSampler, FarAnchorStartsClipsWithAFrameBeforeTheRest) {
  ClipSamplerOptions o;
  o.seed = 6;
  o.min_views = 3;
  o.max_views = 6;
  o.strides = {1, 2};
  o.reverse_probability = 0.5;
  const std::vector<SequencePtr> seqs = {PosedSequence(150), PosedSequence(90)};
  const std::vector<ClipRef> plain = ClipSampler(seqs, o).Clips(0);
  o.far_anchor_probability = 1.0;
  o.far_anchor_max_gap = 40;
  const std::vector<ClipRef> shaped = ClipSampler(seqs, o).Clips(0);
  ASSERT_FALSE(shaped.empty());
  int anchored = 0, far = 0;
  for (const ClipRef& c : shaped) {
    ASSERT_GE(c.frames.size(), 3u);
    ASSERT_LE(c.frames.size(), 6u);
    const std::size_t n = seqs[c.sequence]->size();
    for (std::size_t f : c.frames) EXPECT_LT(f, n);
    // The frames after the first keep one stride and one direction.
    const bool backwards = c.frames[2] < c.frames[1];
    const int64_t step = static_cast<int64_t>(c.frames[2]) - static_cast<int64_t>(c.frames[1]);
    for (std::size_t i = 2; i < c.frames.size(); ++i) {
      EXPECT_EQ(static_cast<int64_t>(c.frames[i]) - static_cast<int64_t>(c.frames[i - 1]), step);
    }
    const int64_t gap = static_cast<int64_t>(c.frames[1]) - static_cast<int64_t>(c.frames[0]);
    if (gap == step) continue;  // the sequence's first (or, reversed, last) frame: no room for an anchor
    ++anchored;
    EXPECT_EQ(backwards, gap < 0) << "the anchor comes before the clip in clip order";
    EXPECT_GE(std::abs(gap), 1);
    EXPECT_LE(std::abs(gap), 40 + std::abs(step));
    far += std::abs(gap) > 2 * std::abs(step) ? 1 : 0;
  }
  EXPECT_GT(anchored, static_cast<int>(shaped.size()) * 3 / 4);
  EXPECT_GT(far, anchored / 2);
  EXPECT_EQ(ClipSampler(seqs, o).Clips(0).size(), shaped.size());  // deterministic
  // Off (the default) the sampler draws exactly what it drew before the option existed.
  o.far_anchor_probability = 0.0;
  const std::vector<ClipRef> off = ClipSampler(seqs, o).Clips(0);
  ASSERT_EQ(off.size(), plain.size());
  for (std::size_t i = 0; i < off.size(); ++i) EXPECT_EQ(off[i].frames, plain[i].frames);
  o.far_anchor_probability = 0.5;
  o.far_anchor_max_gap = 0;
  EXPECT_THROW(o.Check(), InputError);
  o.far_anchor_max_gap = 10;
  o.far_anchor_probability = -0.1;
  EXPECT_THROW(o.Check(), InputError);
}

TEST(MixtureClipSampler, SharesFollowTheWeightsAndEachComponentIsReadInOrder) {
  ClipSamplerOptions o;
  o.min_views = 4;
  o.max_views = 4;
  o.strides = {1};
  ClipSamplerOptions o2 = o;
  o2.seed = 5;
  // Component 0: 100 frames (about 25 clips per epoch); component 1: 2 x 40 frames (about 20).
  const ClipSampler big({PosedSequence(100)}, o), small({PosedSequence(40), PosedSequence(41)}, o2);
  const MixtureClipSampler mixture({big, small}, {1.0, 3.0}, 11);
  ASSERT_EQ(mixture.sequences().size(), 3u);
  EXPECT_EQ(mixture.ComponentOf(0), 0u);
  EXPECT_EQ(mixture.ComponentOf(1), 1u);
  EXPECT_EQ(mixture.ComponentOf(2), 1u);
  const int64_t total = static_cast<int64_t>(big.Clips(0).size() + small.Clips(0).size());
  EXPECT_EQ(mixture.clips_per_epoch(0), std::llround(total * 0.25));
  EXPECT_EQ(mixture.clips_per_epoch(1), std::llround(total * 0.75));
  // Component 1's clips over mixture epochs 0..3 are its own epochs' clips, in order, without a gap.
  std::vector<std::vector<std::size_t>> expected, got;
  for (int64_t k = 0; k < 8; ++k) {
    for (const ClipRef& c : small.Clips(k)) {
      expected.push_back(c.frames);
      expected.back().push_back(c.sequence);
    }
  }
  for (int64_t e = 0; e < 4; ++e) {
    const std::vector<ClipRef> clips = mixture.Clips(e);
    EXPECT_EQ(static_cast<int64_t>(clips.size()), mixture.clips_per_epoch(0) + mixture.clips_per_epoch(1));
    // The order inside an epoch is shuffled; component 1's clips are recovered by their position in
    // its stream, which is what matters: every clip once, none skipped.
    std::vector<std::vector<std::size_t>> mine;
    for (const ClipRef& c : clips) {
      if (mixture.ComponentOf(c.sequence) != 1) continue;
      mine.push_back(c.frames);
      mine.back().push_back(c.sequence - 1);
    }
    EXPECT_EQ(static_cast<int64_t>(mine.size()), mixture.clips_per_epoch(1));
    got.insert(got.end(), mine.begin(), mine.end());
  }
  auto sorted = [](std::vector<std::vector<std::size_t>> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  expected.resize(got.size());
  EXPECT_EQ(sorted(got), sorted(expected));
  // Deterministic.
  const MixtureClipSampler again({big, small}, {1.0, 3.0}, 11);
  ASSERT_EQ(again.Clips(2).size(), mixture.Clips(2).size());
  for (std::size_t i = 0; i < again.Clips(2).size(); ++i) {
    EXPECT_EQ(again.Clips(2)[i].frames, mixture.Clips(2)[i].frames);
    EXPECT_EQ(again.Clips(2)[i].sequence, mixture.Clips(2)[i].sequence);
  }
  // One component: exactly that sampler.
  const MixtureClipSampler single({big}, {2.0}, 11);
  ASSERT_EQ(single.Clips(3).size(), big.Clips(3).size());
  for (std::size_t i = 0; i < big.Clips(3).size(); ++i) EXPECT_EQ(single.Clips(3)[i].frames, big.Clips(3)[i].frames);
}

// Ranks step in lockstep: every rank's mixture epoch has the same length (each rank reads its own
// shard of every component, as the first test checks for one rank).
TEST(MixtureClipSampler, RanksGetEqualCounts) {
  ClipSamplerOptions o;
  o.min_views = 4;
  o.max_views = 6;
  std::vector<std::vector<std::vector<std::size_t>>> per_rank;
  for (int rank = 0; rank < 2; ++rank) {
    ClipSamplerOptions a = o, b = o;
    a.rank = b.rank = rank;
    a.world_size = b.world_size = 2;
    b.seed = 9;
    const MixtureClipSampler mixture({ClipSampler({PosedSequence(120)}, a), ClipSampler({PosedSequence(90)}, b)},
                                     {1.0, 1.0}, 3);
    per_rank.emplace_back();
    for (const ClipRef& c : mixture.Clips(1)) {
      per_rank.back().push_back(c.frames);
      per_rank.back().back().push_back(c.sequence);
    }
  }
  ASSERT_GT(per_rank[0].size(), 10u);
  EXPECT_EQ(per_rank[0].size(), per_rank[1].size());
  EXPECT_NE(per_rank[0], per_rank[1]);
}

TEST(ViewPreprocess, TargetSizesOfBothRules) {
  int w, h;
  Da3TargetSize(640, 480, 504, 14, &w, &h);
  EXPECT_EQ(w, 504);
  EXPECT_EQ(h, 378);
  Da3TargetSize(1920, 1080, 504, 14, &w, &h);  // 283.5 -> 280
  EXPECT_EQ(h, 280);
  Da3TargetSize(480, 640, 504, 14, &w, &h);
  EXPECT_EQ(w, 378);
  EXPECT_EQ(h, 504);
  Frame f;
  f.image = cv::Mat(1080, 1920, CV_8UC3, cv::Scalar(100, 150, 200));
  f.depth = cv::Mat(1080, 1920, CV_32FC1, cv::Scalar(2.0f));
  f.valid_mask = cv::Mat(1080, 1920, CV_8UC1, cv::Scalar(255));
  f.intrinsics = {1000, 1000, 960, 540};
  ViewPreprocessOptions o;  // r3: 1920x1080 -> 504x284 -> cropped to 504x280 (r3_official.md d)
  const NetworkView v = PreprocessView(f, o);
  EXPECT_EQ(v.width, 504);
  EXPECT_EQ(v.height, 280);
  EXPECT_EQ(v.image.size(), 3u * 504 * 280);
  EXPECT_EQ(v.depth.size(), cv::Size(504, 280));
  const double s = 504.0 / 1920.0, sy = 284.0 / 1080.0;
  EXPECT_NEAR(v.intrinsics.fx, 1000 * s, 1e-9);
  EXPECT_NEAR(v.intrinsics.fy, 1000 * sy, 1e-9);
  EXPECT_NEAR(v.intrinsics.cy, 540 * sy - 2, 1e-9);  // crop 2 rows from the top
  // ImageNet normalisation of a uniform colour: (200/255 - 0.406) / 0.225 in the blue plane.
  EXPECT_NEAR(v.image[2 * 504 * 280 + 1000], (200 / 255.0 - 0.406) / 0.225, 1e-4);
  EXPECT_NEAR(v.image[1000], (100 / 255.0 - 0.485) / 0.229, 1e-4);
}

TEST(ViewPreprocess, ResizedDepthAndIntrinsicsStayConsistent) {
  // A synthetic frame: unprojecting the preprocessed depth with the updated intrinsics gives the
  // same 3D points as the original (nearest-neighbour depth, so compare at exact pixel maps).
  SyntheticSceneOptions so;
  so.width = 280;
  so.height = 210;
  so.frames = 1;
  const Frame f = SyntheticScene(so).Render(0);
  for (const char* rule : {"da3", "r3"}) {
    ViewPreprocessOptions o;
    o.resize = rule;
    o.long_side = 140;
    const NetworkView v = PreprocessView(f, o);
    EXPECT_EQ(v.width % 14, 0);
    EXPECT_EQ(v.height % 14, 0);
    // Pixel (u, v) of the view sees the ray of original pixel K^-1 ... compare ray directions.
    int agree = 0, total = 0;
    for (int r = 0; r < v.height; r += 7)
      for (int c = 0; c < v.width; c += 7) {
        const Eigen::Vector3d p = v.depth.at<float>(r, c) * v.intrinsics.Ray(c, r);
        const Eigen::Vector2d uv = f.intrinsics.Project(p);
        const int u0 = static_cast<int>(std::lround(uv.x())), v0 = static_cast<int>(std::lround(uv.y()));
        ++total;
        if (u0 >= 0 && v0 >= 0 && u0 < f.depth.cols && v0 < f.depth.rows &&
            std::abs(f.depth.at<float>(v0, u0) - p.z()) < 0.02 * p.z())
          ++agree;
      }
    EXPECT_GT(agree, 0.9 * total) << rule;
  }
}

TEST(ViewPreprocess, SceneNormalisationMakesFirstPoseIdentityAndMeanDistanceOne) {
  SyntheticSceneOptions so;
  so.width = 64;
  so.height = 48;
  so.frames = 3;
  const SyntheticScene scene(so);
  ViewPreprocessOptions o;
  o.resize = "da3";
  o.long_side = 56;
  std::vector<NetworkView> views;
  for (int i = 0; i < 3; ++i) views.push_back(PreprocessView(scene.Render(i), o));
  const Rigid3 rel = RelativePose(views[0].world_from_cam, views[2].world_from_cam);
  const double scale = NormalizeClipScene(views);
  EXPECT_GT(scale, 0.5);
  EXPECT_TRUE(views[0].world_from_cam.Matrix().isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  EXPECT_TRUE(views[2].world_from_cam.rotation().isApprox(rel.rotation(), 1e-12));
  EXPECT_NEAR((views[2].world_from_cam.translation() * scale - rel.translation()).norm(), 0, 1e-9);
  double sum = 0;
  std::size_t n = 0;
  for (const NetworkView& v : views)
    for (int r = 0; r < v.depth.rows; ++r)
      for (int c = 0; c < v.depth.cols; ++c) {
        const float d = v.depth.at<float>(r, c);
        if (d > 0) {
          sum += (v.world_from_cam * (d * v.intrinsics.Ray(c, r))).norm();
          ++n;
        }
      }
  EXPECT_NEAR(sum / n, 1.0, 1e-5);
}

TEST(ClipPrefetcher, ThreadedOutputEqualsSynchronousAndIsOrdered) {
  SyntheticSceneOptions so;
  so.width = 56;
  so.height = 42;
  so.frames = 24;
  ClipSamplerOptions co;
  co.max_views = 6;
  co.frames_per_batch = 12;
  const ClipSampler sampler({MakeSyntheticSequence(so)}, co);
  ClipPrefetcherOptions po;
  po.preprocess.resize = "da3";
  po.preprocess.long_side = 56;
  po.preprocess.augment = true;
  auto run = [&](int threads) {
    po.threads = threads;
    ClipPrefetcher p(sampler, 1, po);
    std::vector<LoadedBatch> out;
    LoadedBatch b;
    while (p.Next(&b)) out.push_back(b);
    return out;
  };
  const auto sync = run(0), threaded = run(2);
  ASSERT_EQ(sync.size(), sampler.Batches(1).size());
  ASSERT_EQ(sync.size(), threaded.size());
  for (std::size_t i = 0; i < sync.size(); ++i) {
    ASSERT_EQ(sync[i].size(), threaded[i].size());
    for (std::size_t c = 0; c < sync[i].size(); ++c) {
      EXPECT_EQ(sync[i][c].frames, sampler.Batches(1)[i][c].frames);
      EXPECT_EQ(sync[i][c].frames, threaded[i][c].frames);
      for (std::size_t v = 0; v < sync[i][c].views.size(); ++v)
        EXPECT_EQ(sync[i][c].views[v].image, threaded[i][c].views[v].image);
    }
  }
  // Augmentation changes the colours.
  po.preprocess.augment = false;
  const auto plain = run(0);
  EXPECT_NE(plain[0][0].views[0].image, sync[0][0].views[0].image);
}

}  // namespace
}  // namespace rrr
