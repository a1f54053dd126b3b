// The streaming reconstructor against the official R^3 streaming runs recorded on the tiny
// random-weight parity model (tests/data/reconstruct/README.md): the same KV cache contents,
// evaluated edges, post scores and keyframes at every step, and poses / intrinsics / depths within
// 1e-4 relative; incremental KV steps equal a batch causal forward over the same context; the
// streamed poses equal the back-end's aggregation recomputed offline from the same edges; drought
// fallbacks (accepted and rejected replays) keep the KV cache and the context in step; and
// full-context mode on the same clip.
#include "rrr/reconstruct/reconstructor.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/tensor_io.h"
#include "rrr/stream/pose_aggregation.h"

namespace rrr {
namespace {

const std::string kData = RRR_TEST_DATA_DIR;
const std::string kWeights = kData + "/parity/r3_tiny_a/weights.safetensors";
const std::string kModel = kData + "/parity/r3_tiny_a/model.json";
const std::string kInputs = kData + "/reconstruct/r3_tiny_a/inputs.safetensors";
const std::string kRuns = kData + "/reconstruct/r3_tiny_a/streaming_run.safetensors";
const std::string kRunsJson = kData + "/reconstruct/r3_tiny_a/streaming_run.json";

std::shared_ptr<Da3NetworkImpl> Network() {
  static std::shared_ptr<Da3NetworkImpl> net = LoadReconstructionNetwork(kWeights, kModel, "cpu");
  return net;
}

std::vector<SourceFrame> StreamFrames() {
  FrameSourceOptions o;
  o.input_key = "stream_images";
  auto source = OpenFrameSource(kInputs, o);
  std::vector<SourceFrame> frames;
  while (auto f = source->Next()) frames.push_back(std::move(*f));
  return frames;
}

nlohmann::json Runs() {
  std::ifstream in(kRunsJson);
  return nlohmann::json::parse(in);
}

// max |a - b| / max |b| over a block (relative to the block's magnitude).
double RelativeError(const std::vector<float>& a, const float* b, size_t n) {
  double diff = 0.0, scale = 0.0;
  for (size_t k = 0; k < n; ++k) {
    diff = std::max(diff, std::abs(double(a[k]) - b[k]));
    scale = std::max(scale, std::abs(double(b[k])));
  }
  return diff / std::max(scale, 1e-12);
}

struct RecordedRun {
  std::vector<float> c2w, intrinsics, depth, depth_conf;
};

RecordedRun LoadRun(const std::string& run) {
  SafetensorsReader reader(kRuns);
  return {reader.ReadFloat32(run + ".c2w_3x4"), reader.ReadFloat32(run + ".intrinsics"),
          reader.ReadFloat32(run + ".depth"), reader.ReadFloat32(run + ".depth_conf")};
}

struct RunErrors {
  double pose = 0.0, depth = 0.0;          // max relative errors over the frames after the first reset
  std::vector<ReconstructedFrame> resets;  // the frames that reset the segment
};

// `overrides` on the preset; poses, intrinsics and depths of every frame are compared; the keyframe
// bank after every step only when `bank_per_step`.
RunErrors CheckRun(const std::string& preset, const std::string& run, const std::vector<std::string>& overrides = {},
                   bool bank_per_step = true) {
  RunErrors errors;
  const std::vector<SourceFrame> frames = StreamFrames();
  EXPECT_EQ(frames.size(), 10u);
  if (frames.size() != 10u) return errors;
  const nlohmann::json rec = Runs()[run];
  const RecordedRun ref = LoadRun(run);
  ReconstructorOptions ro;
  ro.keep_pair_edges = true;
  Reconstructor reconstructor(Network(), ResolveStreamOptions(preset, overrides), ro);
  const size_t hw = 42 * 56;
  std::map<int64_t, Rigid3> poses;
  bool after_reset = false;  // a frame at or after the first reset
  for (size_t j = 0; j < frames.size(); ++j) {
    SCOPED_TRACE(preset + " frame " + std::to_string(j));
    const ReconstructedFrame r = reconstructor.Push(frames[j]);
    EXPECT_TRUE(r.accepted);
    if (!r.accepted) return errors;
    after_reset = after_reset || r.reset != ResetReason::kNone;
    const nlohmann::json& step = rec["per_step"][j];
    if (r.reset == ResetReason::kNone) {
      EXPECT_EQ(r.cache, step["cache_frame_ids"].get<std::vector<int64_t>>());
    } else {
      // per_step is recorded before the step's fallback: the cache then was the context + j; after
      // the reset it holds the replayed bridge.
      std::vector<int64_t> before = r.references;
      before.push_back(static_cast<int64_t>(j));
      EXPECT_EQ(before, step["cache_frame_ids"].get<std::vector<int64_t>>());
      EXPECT_FALSE(rec["fallback_events"].empty());
      if (rec["fallback_events"].empty()) return errors;
      EXPECT_EQ(rec["fallback_events"][0]["at_frame"].get<size_t>(), j);
      EXPECT_EQ(r.bridge, rec["fallback_events"][0]["bridge"].get<std::vector<int64_t>>());
      EXPECT_EQ(r.cache, r.bridge);
      errors.resets.push_back(r);
    }
    EXPECT_EQ(reconstructor.CacheFrameIds(), r.cache);
    // The official registry admits a frame after its cache update, so the bank after frame j is the
    // memory_bank_ids recorded at step j + 1 (at the end: keyframe_ids).
    const nlohmann::json& bank =
        j + 1 < frames.size() ? rec["per_step"][j + 1]["memory_bank_ids"] : rec["keyframe_ids"];
    if (bank_per_step) {
      EXPECT_EQ(reconstructor.KeyframeIds(), bank.get<std::vector<int64_t>>());
    }
    if (j > 0) {
      std::vector<int64_t> evaluated = r.references;
      evaluated.push_back(static_cast<int64_t>(j));
      EXPECT_EQ(evaluated, rec["rel_pose_frame_ids_per_step"][j - 1].get<std::vector<int64_t>>());
    }
    const double post = rec["frame_post_scores"][std::to_string(j)].get<double>();
    EXPECT_NEAR(r.score, post, 1e-4 * std::abs(post));

    poses[static_cast<int64_t>(j)] = r.cam_from_world;
    // camera/*.npz pose: c2w 3x4 (the top of our 4x4).
    const Eigen::Matrix<double, 3, 4> m = r.world_from_cam.Matrix3x4();
    std::vector<float> ours(12);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 4; ++b) ours[a * 4 + b] = static_cast<float>(m(a, b));
    const double pose_error = RelativeError(ours, ref.c2w.data() + 12 * j, 12);
    EXPECT_LT(pose_error, 1e-4);
    const Eigen::Matrix3d k = r.intrinsics.Matrix();
    std::vector<float> ko(9);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) ko[a * 3 + b] = static_cast<float>(k(a, b));
    EXPECT_LT(RelativeError(ko, ref.intrinsics.data() + 9 * j, 9), 1e-5);
    const double depth_error = RelativeError(r.depth, ref.depth.data() + hw * j, hw);
    EXPECT_LT(depth_error, 1e-4);
    EXPECT_LT(RelativeError(r.confidence, ref.depth_conf.data() + hw * j, hw), 1e-4);
    if (after_reset) {
      errors.pose = std::max(errors.pose, pose_error);
      errors.depth = std::max(errors.depth, depth_error);
    }

    // The streamed pose is the back-end's aggregation of these very edges, recomputed offline
    // (up to the first reset: after it the bridge frames' poses are the blended ones and the edges
    // are scaled).
    if (j > 0 && !after_reset) {
      std::vector<PoseCandidate> candidates;
      for (const PairEdge& e : r.edges) candidates.push_back({e, poses.at(e.reference)});
      const Rigid3 offline = AggregatePose(candidates, 1.0, reconstructor.stream_options().aggregation).cam_from_world;
      EXPECT_LT((offline.Matrix() - r.cam_from_world.Matrix()).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
  EXPECT_EQ(reconstructor.KeyframeIds(), rec["keyframe_ids"].get<std::vector<int64_t>>());
  return errors;
}

// A generated 42 x 56 frame drifting with t (RGB in [0, 1], ImageNet-normalised like a tensor input).
SourceFrame GeneratedFrame(int64_t t) {
  SourceFrame f;
  f.index = f.source_index = t;
  f.name = "generated " + std::to_string(t);
  f.width = 56;
  f.height = 42;
  f.color = Image8(56, 42, 3);
  f.network_input.resize(3 * 42 * 56);
  const float mean[3] = {0.485f, 0.456f, 0.406f}, stdv[3] = {0.229f, 0.224f, 0.225f};
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 42; ++y)
      for (int x = 0; x < 56; ++x) {
        const float v = 0.5f + 0.25f * std::sin(0.3f * x + 0.2f * t + c) + 0.2f * std::cos(0.21f * y - 0.05f * t);
        f.network_input[(c * 42 + y) * 56 + x] = (v - mean[c]) / stdv[c];
        f.color.pixels[(y * 56 + x) * 3 + c] = static_cast<uint8_t>(std::lround(v * 255));
      }
  return f;
}

// Memory is bounded by the context: with a bank of 3 the KV cache never holds more than the anchor
// plus 3 keyframes, and its allocation stops growing once that size has been reached.
TEST(ReconstructParity, KvCacheIsBoundedByTheContext) {
  Reconstructor reconstructor(
      Network(), ResolveStreamOptions("paper", {"keyframes.max_keyframes=3", "keyframes.max_interval=2"}), {});
  int64_t bytes_at_cap = -1;
  size_t max_cache = 0;
  for (int64_t t = 0; t < 40; ++t) {
    const ReconstructedFrame r = reconstructor.Push(GeneratedFrame(t));
    EXPECT_EQ(reconstructor.CacheFrameIds(), r.cache);
    max_cache = std::max(max_cache, r.cache.size());
    EXPECT_LE(r.cache.size(), 4u) << "frame " << t;
    if (t == 20) bytes_at_cap = reconstructor.KvCacheBytes();
    if (t > 20) {
      EXPECT_EQ(reconstructor.KvCacheBytes(), bytes_at_cap) << "frame " << t;
    }
  }
  EXPECT_EQ(max_cache, 4u);
  EXPECT_GT(bytes_at_cap, 0);
}

TEST(ReconstructParity, OfficialTestRunIsReproduced) { CheckRun("official-test", "test"); }

TEST(ReconstructParity, OfficialLocalRunIsReproduced) { CheckRun("official-local", "local"); }

// fallback_small: all-KV + fallback with a forced reset after frame 5 (bridge [3, 4, 5] replayed with
// full attention). Everything is reproduced at every step: cache contents, bridge, evaluated edges,
// post scores (those after the reset come from the replayed cache), the final keyframes, and the
// poses and depths of all frames -- the reset frame's depth carries the new scale, and the later
// frames compose on the blended bridge poses with the scaled edges (segment.scale depth_ransac).
// The official RANSAC draws its hypotheses from torch's unseeded global generator, ours from a
// seeded one (segment.depth_ransac_seed); the fixture still matches exactly because the ratio
// old / replayed depth of all 7056 bridge pixels lies within a factor exp(0.2) of every other, so
// every hypothesis has every pixel as inlier: the first one drawn wins and its least-squares refit
// covers all pixels, whatever was drawn.
TEST(ReconstructParity, OfficialFallbackSmallRunReproducesEveryFrame) {
  const RunErrors e =
      CheckRun("official-strided", "fallback_small",
               {"segment.max_segment_frames=6", "segment.min_segment_frames=4", "segment.num_bridge_frames=3"},
               /*bank_per_step=*/false);
  ASSERT_EQ(e.resets.size(), 1u);
  const ReconstructedFrame& reset = e.resets[0];
  EXPECT_EQ(reset.reset, ResetReason::kLengthCap);
  EXPECT_TRUE(reset.replay.accepted);
  const DepthScaleEstimate& fit = reset.depth_estimate;
  EXPECT_EQ(fit.pixels, 3 * 42 * 56);  // every pixel of the 3 bridge frames passes the filters
  EXPECT_TRUE(fit.independent_of_draws);
  EXPECT_EQ(fit.best_inliers, fit.pixels);
  const double recorded = Runs()["fallback_small"]["fallback_events"][0]["scale_factor_after"].get<double>();
  EXPECT_NEAR(reset.replay.scale, recorded, 1e-6 * recorded);
  EXPECT_EQ(reset.scale_factor, reset.replay.scale);  // applied to the reset frame's depth
  std::printf(
      "[fallback_small] scale %.9f (official %.9f; pose-distance %.7f, depth-RANSAC %.9f); after the "
      "reset: max relative error pose %.3g, depth %.3g\n",
      reset.replay.scale, recorded, reset.replay.pose_scale, reset.replay.depth_scale.value_or(0.0), e.pose, e.depth);
}

// Drought fallbacks on the network (no recorded official run has one): with an absolute drought
// threshold above every score, droughts fire as soon as allowed; an accepted replay replaces the KV
// cache by the bridge, a rejected one keeps the live cache (all-KV: the context and the frame), and
// the KV cache always holds the back-end's context.
TEST(ReconstructParity, DroughtFallbacksKeepTheKvCacheAndTheContextInStep) {
  int total_rejected = 0;
  for (const auto& [preset, bridge] :
       std::vector<std::pair<std::string, int>>{{"official-strided", 3}, {"official-long", 3}, {"official-long", 8}}) {
    Reconstructor reconstructor(
        Network(),
        ResolveStreamOptions(
            preset, {"segment.max_segment_frames=0", "segment.drought_threshold=5", "segment.min_segment_frames=4",
                     "segment.num_bridge_frames=" + std::to_string(bridge)}),
        {});
    int accepted = 0, rejected = 0;
    for (int64_t t = 0; t < 24; ++t) {
      SCOPED_TRACE(preset + " frame " + std::to_string(t));
      const ReconstructedFrame r = reconstructor.Push(GeneratedFrame(t));
      EXPECT_EQ(reconstructor.CacheFrameIds(), r.cache);
      for (float d : r.depth) ASSERT_TRUE(std::isfinite(d));
      ASSERT_TRUE(r.world_from_cam.AllFinite());
      if (r.reset == ResetReason::kNone) continue;
      EXPECT_EQ(r.reset, ResetReason::kDrought);
      if (r.replay.accepted) {
        ++accepted;
        EXPECT_EQ(r.cache, r.bridge);
        EXPECT_EQ(r.scale_factor, r.replay.scale);
      } else {
        ++rejected;
        std::printf("[drought %s] rejected at %lld: last bridge score %.4f -> %.4f\n", preset.c_str(),
                    static_cast<long long>(t), r.replay.old_scores.back(), r.replay.new_scores.back());
        EXPECT_LT(r.replay.new_scores.back(), r.replay.old_scores.back());
        std::vector<int64_t> before = r.references;
        before.push_back(t);
        if (preset == "official-strided") {
          EXPECT_EQ(r.cache, before);
        }
        for (int64_t f : r.cache) EXPECT_NE(std::find(before.begin(), before.end(), f), before.end());
      }
    }
    std::printf("[drought %s, bridge %d] %d replays accepted, %d rejected\n", preset.c_str(), bridge, accepted,
                rejected);
    EXPECT_GT(accepted + rejected, 0);
    total_rejected += rejected;
  }
  // official-long with an 8-frame bridge rejects a replay on this clip (keyframes-mode rejection).
  EXPECT_GT(total_rejected, 0);
}

// With every frame kept (official-test, kv_cache_mode all) each streamed step equals the batch
// frame-causal forward of the whole clip. (With a pruned context it cannot: a cached frame's keys
// and values are those of its own step, computed against the context it had then -- the official
// online semantics, reproduced by OfficialLocalRunIsReproduced.)
TEST(ReconstructParity, IncrementalKvStepsEqualTheBatchCausalForward) {
  const std::vector<SourceFrame> frames = StreamFrames();
  ReconstructorOptions ro;
  ro.keep_pair_edges = true;
  Reconstructor reconstructor(Network(), ResolveStreamOptions("official-test", {}), ro);
  std::vector<ReconstructedFrame> streamed;
  std::vector<torch::Tensor> images;
  for (const SourceFrame& f : frames) {
    streamed.push_back(reconstructor.Push(f));
    images.push_back(
        torch::from_blob(const_cast<float*>(f.network_input.data()), {1, 1, 3, f.height, f.width}).clone());
  }
  torch::NoGradGuard no_grad;
  NetworkForwardOptions fo;
  fo.attention = GlobalAttentionMode::kCausal;
  fo.compute_ray = false;
  const NetworkOutput batch = Network()->forward(torch::cat(images, 1), fo);
  for (size_t j = 0; j < frames.size(); ++j) {
    const torch::Tensor d = batch.depth.select(1, j).contiguous();
    EXPECT_LT(RelativeError(streamed[j].depth, d.data_ptr<float>(), d.numel()), 1e-5) << "frame " << j;
    // ...and so do the edges i -> j (the batch pair head evaluates i < j).
    for (const PairEdge& e : streamed[j].edges) {
      const double logit = batch.relative.rel_conf_r[0][e.reference][j].item<double>();
      EXPECT_NEAR(e.rotation_logit, logit, 1e-4 * (1.0 + std::abs(logit))) << e.reference << " -> " << j;
      const double tx = batch.relative.rel_t[0][e.reference][j][0].item<double>();
      EXPECT_NEAR(e.target_from_reference.translation().x(), tx, 1e-4 * (1.0 + std::abs(tx)));
    }
  }
}

TEST(ReconstructParity, FirstFourStreamedFramesEqualTheRecordedCausalForward) {
  // outputs.safetensors: the official causal batch forward of the first 4 stream frames.
  const std::vector<SourceFrame> frames = StreamFrames();
  Reconstructor reconstructor(Network(), ResolveStreamOptions("official-test", {}), {});
  SafetensorsReader outputs(kData + "/parity/r3_tiny_a/outputs.safetensors");
  const std::vector<float> depth = outputs.ReadFloat32("depth");
  for (int j = 0; j < 4; ++j) {
    const ReconstructedFrame r = reconstructor.Push(frames[j]);
    EXPECT_LT(RelativeError(r.depth, depth.data() + 42 * 56 * j, 42 * 56), 1e-4) << "frame " << j;
  }
}

TEST(ReconstructParity, FullContextModeUsesAllPairsAndRefinesWithThePoseGraph) {
  std::vector<SourceFrame> frames = StreamFrames();
  frames.resize(4);
  ReconstructorOptions ro;
  ro.keep_pair_edges = true;
  const FullContextResult full = ReconstructFullContext(Network(), frames, ResolveStreamOptions("paper", {}), ro);
  ASSERT_EQ(full.frames.size(), 4u);
  // Depth = the recorded bidirectional ("full.") forward.
  SafetensorsReader outputs(kData + "/parity/r3_tiny_a/outputs.safetensors");
  const std::vector<float> depth = outputs.ReadFloat32("full.depth");
  const std::vector<float> rel_t = outputs.ReadFloat32("full.rel_t");
  for (int j = 0; j < 4; ++j) {
    EXPECT_LT(RelativeError(full.frames[j].depth, depth.data() + 42 * 56 * j, 42 * 56), 1e-4);
    ASSERT_EQ(full.frames[j].edges.size(), 3u);  // every other frame -> j
    for (const PairEdge& e : full.frames[j].edges) {
      const float* t = rel_t.data() + 3 * (e.reference * 4 + j);
      EXPECT_NEAR(e.target_from_reference.translation().x(), t[0], 1e-4 * (1 + std::abs(t[0])));
      EXPECT_NEAR(e.target_from_reference.translation().z(), t[2], 1e-4 * (1 + std::abs(t[2])));
    }
  }
  EXPECT_TRUE(full.frames[0].cam_from_world.Matrix().isIdentity(1e-12));  // T_1 fixed
  EXPECT_LE(full.refine_report.final_cost, full.refine_report.initial_cost);
  EXPECT_GT(full.refine_report.iterations, 0);
}

TEST(ReconstructParity, KnownIntrinsicsOverrideThePredictedFocal) {
  std::vector<SourceFrame> frames = StreamFrames();
  ReconstructorOptions ro;
  ro.intrinsics = {50.0, 51.0, 28.0, 21.0};
  Reconstructor reconstructor(Network(), ResolveStreamOptions("official-test", {}), ro);
  const ReconstructedFrame r = reconstructor.Push(frames[0]);
  EXPECT_EQ(r.intrinsics.fx, 50.0);
  EXPECT_EQ(r.intrinsics.fy, 51.0);
  EXPECT_EQ(r.intrinsics.cx, 28.0);
  EXPECT_NE(r.predicted_intrinsics.fx, 50.0);
  ro.intrinsics = {50.0, -1.0, 28.0, 21.0};
  EXPECT_THROW(Reconstructor(Network(), ResolveStreamOptions("official-test", {}), ro), InputError);
}

TEST(ReconstructParity, CheckpointOfTheWrongArchitectureIsAClearError) {
  const std::string path = (std::filesystem::temp_directory_path() / "rrr_reconstruct_wrong_model.json").string();
  {
    std::ifstream in(kModel);
    nlohmann::json m = nlohmann::json::parse(in);
    m["backbone"]["embed_dim"] = 128;
    m["backbone"]["num_heads"] = 8;
    std::ofstream(path) << m.dump();
  }
  try {
    LoadReconstructionNetwork(kWeights, path, "cpu");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("weights.safetensors"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rrr
