// The streaming reconstructor against the official R^3 streaming runs recorded on the tiny
// random-weight parity model (tests/data/reconstruct/README.md): the same KV cache contents,
// evaluated edges, post scores and keyframes at every step, and poses / intrinsics / depths within
// 1e-4 relative; incremental KV steps equal a batch causal forward over the same context; the
// streamed poses equal the back-end's aggregation recomputed offline from the same edges; and
// full-context mode on the same clip.
#include "rrr/stream/reconstructor.h"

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

void CheckRun(const std::string& preset, const std::string& run) {
  const std::vector<SourceFrame> frames = StreamFrames();
  ASSERT_EQ(frames.size(), 10u);
  const nlohmann::json rec = Runs()[run];
  const RecordedRun ref = LoadRun(run);
  ReconstructorOptions ro;
  ro.keep_pair_edges = true;
  Reconstructor reconstructor(Network(), ResolveStreamOptions(preset, {}), ro);
  const size_t hw = 42 * 56;
  std::map<int64_t, Rigid3> poses;
  for (size_t j = 0; j < frames.size(); ++j) {
    SCOPED_TRACE(preset + " frame " + std::to_string(j));
    const ReconstructedFrame r = reconstructor.Push(frames[j]);
    ASSERT_TRUE(r.accepted);
    const nlohmann::json& step = rec["per_step"][j];
    EXPECT_EQ(r.cache, step["cache_frame_ids"].get<std::vector<int64_t>>());
    EXPECT_EQ(reconstructor.CacheFrameIds(), r.cache);
    EXPECT_EQ(reconstructor.KeyframeIds(), step["memory_bank_ids"].get<std::vector<int64_t>>());
    if (j > 0) {
      std::vector<int64_t> evaluated = r.references;
      evaluated.push_back(static_cast<int64_t>(j));
      EXPECT_EQ(evaluated, rec["rel_pose_frame_ids_per_step"][j - 1].get<std::vector<int64_t>>());
    }
    const double post = rec["frame_post_scores"][std::to_string(j)].get<double>();
    EXPECT_NEAR(r.score, post, 1e-4 * std::abs(post));

    // camera/*.npz pose: c2w 3x4 (the top of our 4x4).
    const Eigen::Matrix<double, 3, 4> m = r.world_from_cam.Matrix3x4();
    std::vector<float> ours(12);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 4; ++b) ours[a * 4 + b] = static_cast<float>(m(a, b));
    EXPECT_LT(RelativeError(ours, ref.c2w.data() + 12 * j, 12), 1e-4);
    const Eigen::Matrix3d k = r.intrinsics.Matrix();
    std::vector<float> ko(9);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) ko[a * 3 + b] = static_cast<float>(k(a, b));
    EXPECT_LT(RelativeError(ko, ref.intrinsics.data() + 9 * j, 9), 1e-5);
    EXPECT_LT(RelativeError(r.depth, ref.depth.data() + hw * j, hw), 1e-4);
    EXPECT_LT(RelativeError(r.confidence, ref.depth_conf.data() + hw * j, hw), 1e-4);

    // The streamed pose is the back-end's aggregation of these very edges, recomputed offline.
    if (j > 0) {
      std::vector<PoseCandidate> candidates;
      for (const PairEdge& e : r.edges) candidates.push_back({e, poses.at(e.reference)});
      const Rigid3 offline = AggregatePose(candidates, 1.0, reconstructor.stream_options().aggregation).cam_from_world;
      EXPECT_LT((offline.Matrix() - r.cam_from_world.Matrix()).cwiseAbs().maxCoeff(), 1e-12);
    }
    poses[static_cast<int64_t>(j)] = r.cam_from_world;
  }
  EXPECT_EQ(reconstructor.KeyframeIds(), rec["keyframe_ids"].get<std::vector<int64_t>>());
}

TEST(ReconstructParity, OfficialTestRunIsReproduced) { CheckRun("official-test", "test"); }

TEST(ReconstructParity, OfficialLocalRunIsReproduced) { CheckRun("official-local", "local"); }

// A streamed frame's depth equals the batch frame-causal forward over the frames the cache held.
TEST(ReconstructParity, IncrementalKvStepEqualsBatchCausalForwardOverTheContext) {
  const std::vector<SourceFrame> frames = StreamFrames();
  Reconstructor reconstructor(Network(), ResolveStreamOptions("official-local", {}), {});
  ReconstructedFrame last;
  for (const SourceFrame& f : frames) last = reconstructor.Push(f);
  std::vector<int64_t> context = last.references;  // [0, 3, 6, 8] in the recorded run
  ASSERT_EQ(context, (std::vector<int64_t>{0, 3, 6, 8}));
  context.push_back(9);
  std::vector<torch::Tensor> images;
  for (int64_t id : context) {
    const SourceFrame& f = frames[id];
    images.push_back(torch::from_blob(const_cast<float*>(f.network_input.data()), {1, 1, 3, f.height, f.width}).clone());
  }
  torch::NoGradGuard no_grad;
  NetworkForwardOptions fo;
  fo.attention = GlobalAttentionMode::kCausal;
  fo.compute_ray = false;
  const NetworkOutput batch = Network()->forward(torch::cat(images, 1), fo);
  const torch::Tensor d = batch.depth.select(1, 4).contiguous();
  std::vector<float> streamed = last.depth;
  EXPECT_LT(RelativeError(streamed, d.data_ptr<float>(), d.numel()), 1e-5);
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
