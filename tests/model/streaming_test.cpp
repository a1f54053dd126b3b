// tests/model/streaming_test: incremental streaming through the KV cache equals the batch
// frame-causal forward (strict tolerance), eviction equals a batch forward over the remaining
// frames, the cache's memory follows the frames held, block-sparse causal attention equals
// the dense masked computation, and the CPU kernels (tiled attention, split linear) and (LibTorch
// >= 2) the fused attention kernel equal LibTorch's math path in full, frame-causal clip and
// KV-cache streaming forwards.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <thread>
#include <tuple>

#include "rrr/core/error.h"
#include "rrr/model/attention.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/cpu_kernels.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/kv_cache.h"
#include "rrr/model/torch_compat.h"
#include "tests/model/parity_util.h"

namespace rrr {
namespace {

using testing::ExpectStrictClose;
using testing::ParityCase;
using testing::TestDevice;

class Streaming : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    at::set_num_threads(std::max(1u, std::thread::hardware_concurrency()));
    // On RRR_TEST_DEVICE (parity_util.h), in strict fp32 (no TF32 on a GPU).
    const torch::Device device(TestDevice());
    strict_fp32_ = new torch_compat::ScopedStrictFloat32;
    network_ =
        new Da3Network(LoadModelConfig(ParityCase("r3_tiny_a/model.json")), torch::TensorOptions().device(device));
    LoadCheckpoint(*network_, ParityCase("r3_tiny_a/weights.safetensors"));
    (*network_)->eval();
    const SafetensorsReader inputs(ParityCase("r3_tiny_a/inputs.safetensors"));
    images_ = new torch::Tensor(LoadTensorF32(inputs, "images_imagenet_normalized").to(device));
  }
  static void TearDownTestSuite() {
    delete network_;
    delete images_;
    delete strict_fp32_;
  }

  static NetworkOutput Batch(const torch::Tensor& images) {
    NetworkForwardOptions o;
    o.attention = GlobalAttentionMode::kCausal;
    o.compute_ray = false;
    return (*network_)->forward(images, o);
  }
  static NetworkOutput Step(const torch::Tensor& frame, int64_t id, FrameKVCache& cache) {
    NetworkForwardOptions o;
    o.attention = GlobalAttentionMode::kCausal;
    o.compute_ray = false;
    o.cache = &cache;
    o.frame_ids = {id};
    o.reference_frame = id == 0 ? 0 : -1;  // only the stream's first frame gets the reference token
    return (*network_)->forward(frame, o);
  }
  // Compares the per-frame outputs of a streaming step with frame `f` of a batch run.
  static void ExpectSameFrame(const NetworkOutput& step, const NetworkOutput& batch, int64_t f,
                              const std::string& what) {
    ExpectStrictClose(step.depth, batch.depth.narrow(1, f, 1), what + " depth");
    ExpectStrictClose(step.depth_conf, batch.depth_conf.narrow(1, f, 1), what + " depth_conf");
    ExpectStrictClose(step.backbone.camera_token, batch.backbone.camera_token.narrow(1, f, 1), what + " cam_token");
    ExpectStrictClose(step.relative.projected, batch.relative.projected.narrow(1, f, 1), what + " projected");
    ExpectStrictClose(step.relative.fov_hw, batch.relative.fov_hw.narrow(1, f, 1), what + " fov");
    ExpectStrictClose(step.backbone.memory_select_feat, batch.backbone.memory_select_feat.narrow(1, f, 1),
                      what + " memory_select_feat");
    for (size_t k = 0; k < step.backbone.features.size(); ++k) {
      ExpectStrictClose(step.backbone.features[k], batch.backbone.features[k].narrow(1, f, 1),
                        what + " feature " + std::to_string(k));
    }
  }

  static Da3Network* network_;
  static torch::Tensor* images_;
  static torch_compat::ScopedStrictFloat32* strict_fp32_;
};
Da3Network* Streaming::network_ = nullptr;
torch::Tensor* Streaming::images_ = nullptr;
torch_compat::ScopedStrictFloat32* Streaming::strict_fp32_ = nullptr;

TEST_F(Streaming, OneFrameAtATimeEqualsBatchCausal) {
  c10::InferenceMode guard;
  const int64_t s = images_->size(1);
  const NetworkOutput batch = Batch(*images_);
  FrameKVCache cache;
  for (int64_t f = 0; f < s; ++f) {
    const NetworkOutput step = Step(images_->narrow(1, f, 1), f, cache);
    ExpectSameFrame(step, batch, f, "frame " + std::to_string(f));
  }
  EXPECT_EQ(cache.frame_ids(), (std::vector<int64_t>{0, 1, 2, 3}));
  // Memory follows the frames held: capacity at most twice the held tokens.
  const auto& config = (*network_)->config().backbone;
  const int64_t n = cache.tokens_per_frame();
  EXPECT_EQ(n, 1 + (images_->size(3) / 14) * (images_->size(4) / 14));
  const size_t held_bytes = static_cast<size_t>(2) * config.NumGlobalBlocks() * s * n * config.embed_dim * 4;
  EXPECT_GE(cache.bytes(), held_bytes);
  EXPECT_LE(cache.bytes(), 2 * held_bytes);
  EXPECT_EQ(cache.layer(0).held_tokens(), s * n);
}

TEST_F(Streaming, EvictionEqualsBatchOverRemainingFrames) {
  // A frame evicted right after its step (a rejected frame) leaves no trace: the next step equals
  // the batch causal forward over the remaining frames. (An older frame's influence stays in the
  // keys of the frames that attended to it, in the official cache as here, so only the cache
  // bookkeeping is checked for it below.)
  c10::InferenceMode guard;
  FrameKVCache cache;
  for (int64_t f = 0; f < 3; ++f) Step(images_->narrow(1, f, 1), f, cache);
  cache.Evict(2);
  EXPECT_EQ(cache.frame_ids(), (std::vector<int64_t>{0, 1}));
  const NetworkOutput step = Step(images_->narrow(1, 3, 1), 3, cache);
  const torch::Tensor remaining = torch::cat({images_->narrow(1, 0, 2), images_->narrow(1, 3, 1)}, 1);
  const NetworkOutput batch = Batch(remaining);
  ExpectSameFrame(step, batch, 2, "frame 3 after evicting 2");

  // Evicting a middle frame moves the later frames' keys / values down, unchanged.
  const int64_t n = cache.tokens_per_frame();
  const int last = (*network_)->config().backbone.NumGlobalBlocks() - 1;
  const torch::Tensor k3 = cache.layer(last).keys().narrow(1, 2 * n, n).clone();
  const torch::Tensor v0 = cache.layer(0).values().narrow(1, 0, n).clone();
  cache.Evict(1);
  EXPECT_EQ(cache.frame_ids(), (std::vector<int64_t>{0, 3}));
  EXPECT_EQ(cache.layer(last).held_tokens(), 2 * n);
  EXPECT_TRUE(torch::equal(cache.layer(last).keys().narrow(1, n, n), k3));
  EXPECT_TRUE(torch::equal(cache.layer(0).values().narrow(1, 0, n), v0));
  EXPECT_THROW(cache.Evict(1), Error);
  EXPECT_THROW(Step(images_->narrow(1, 0, 1), 3, cache), Error);  // id already held
}

TEST_F(Streaming, UncommittedStepLeavesTheCacheUnchanged) {
  c10::InferenceMode guard;
  FrameKVCache cache;
  Step(images_->narrow(1, 0, 1), 0, cache);
  NetworkForwardOptions o;
  o.attention = GlobalAttentionMode::kCausal;
  o.compute_ray = false;
  o.cache = &cache;
  o.frame_ids = {1};
  o.reference_frame = -1;
  o.commit_to_cache = false;
  const NetworkOutput probe = (*network_)->forward(images_->narrow(1, 2, 1), o);
  EXPECT_EQ(cache.frame_ids(), (std::vector<int64_t>{0}));
  const NetworkOutput batch = Batch(*images_);
  const NetworkOutput step = Step(images_->narrow(1, 1, 1), 1, cache);
  ExpectSameFrame(step, batch, 1, "frame 1 after a dropped probe");
}

// The network's outputs under one attention kernel: a full and a causal clip forward, and a
// frame-by-frame stream through the KV cache (every step's outputs concatenated).
struct KernelRun {
  NetworkOutput full, causal;
  std::vector<NetworkOutput> steps;
};

class AttentionKernels : public Streaming {
 protected:
  // kPlain linear with the math kernel is LibTorch's own ops throughout, the reference.
  static KernelRun RunUnder(AttentionKernel kernel, CpuLinearKernel linear) {
    const ScopedAttentionKernel scope(kernel);
    SetCpuLinearKernel(linear);
    torch::NoGradGuard no_grad;
    KernelRun r;
    NetworkForwardOptions o;
    o.attention = GlobalAttentionMode::kFull;
    o.compute_ray = false;
    r.full = (*network_)->forward(*images_, o);
    r.causal = Batch(*images_);
    FrameKVCache cache;
    for (int64_t f = 0; f < images_->size(1); ++f) {
      r.steps.push_back(Step(images_->narrow(1, f, 1), f, cache));
    }
    SetCpuLinearKernel(CpuLinearKernel::kOneDnn);
    return r;
  }
  static void ExpectSameRuns(const KernelRun& ours, const KernelRun& ref, const std::string& kernel) {
    for (const auto& [name, b, a] :
         {std::tuple<std::string, const NetworkOutput*, const NetworkOutput*>{"full", &ours.full, &ref.full},
          {"causal", &ours.causal, &ref.causal}}) {
      const std::string what = kernel + " " + name;
      ExpectStrictClose(b->depth, a->depth, what + " depth");
      ExpectStrictClose(b->depth_conf, a->depth_conf, what + " depth_conf");
      ExpectStrictClose(b->backbone.camera_token, a->backbone.camera_token, what + " camera token");
      ExpectStrictClose(b->relative.rel_t, a->relative.rel_t, what + " rel_t");
      ExpectStrictClose(b->relative.rel_q, a->relative.rel_q, what + " rel_q");
      for (size_t k = 0; k < a->backbone.features.size(); ++k) {
        ExpectStrictClose(b->backbone.features[k], a->backbone.features[k], what + " feature " + std::to_string(k));
      }
    }
    ASSERT_EQ(ours.steps.size(), ref.steps.size());
    for (size_t f = 0; f < ref.steps.size(); ++f) {
      const std::string what = kernel + " KV step " + std::to_string(f);
      ExpectStrictClose(ours.steps[f].depth, ref.steps[f].depth, what + " depth");
      ExpectStrictClose(ours.steps[f].backbone.camera_token, ref.steps[f].backbone.camera_token,
                        what + " camera token");
      for (size_t k = 0; k < ref.steps[f].backbone.features.size(); ++k) {
        ExpectStrictClose(ours.steps[f].backbone.features[k], ref.steps[f].backbone.features[k],
                          what + " feature " + std::to_string(k));
      }
    }
    // And the causal clip is the streaming run's frames (the cache and the block-sparse clip agree).
    for (size_t f = 0; f < ours.steps.size(); ++f) {
      ExpectSameFrame(ours.steps[f], ours.causal, static_cast<int64_t>(f), kernel + " frame " + std::to_string(f));
    }
  }
};

TEST_F(AttentionKernels, TiledKernelAndCpuLinearKernelsEqualLibTorchsOps) {
  EXPECT_EQ(EffectiveAttentionKernel(), AttentionKernel::kTiled);  // the defaults for CPU inference
  EXPECT_EQ(CurrentCpuLinearKernel(), CpuLinearKernel::kOneDnn);
  ASSERT_GE(at::get_num_threads(), 1);
  const KernelRun reference = RunUnder(AttentionKernel::kMath, CpuLinearKernel::kPlain);
  ExpectSameRuns(RunUnder(AttentionKernel::kAuto, CpuLinearKernel::kSplit), reference, "tiled + split linear");
  if (OneDnnAvailable()) {
    ExpectSameRuns(RunUnder(AttentionKernel::kAuto, CpuLinearKernel::kOneDnn), reference, "tiled + oneDNN linear");
  }
}

TEST_F(AttentionKernels, FusedKernelEqualsTheMathPath) {
  if (!torch_compat::kHasFusedAttention) {
    // 1.13 has no fused kernel: asking for it is a clear error.
    EXPECT_THROW(SetAttentionKernel(AttentionKernel::kFused), Error);
    GTEST_SKIP() << "LibTorch " << torch_compat::TorchVersion() << " has no scaled_dot_product_attention";
  }
  const KernelRun math = RunUnder(AttentionKernel::kMath, CpuLinearKernel::kPlain);
  ExpectSameRuns(RunUnder(AttentionKernel::kFused, CpuLinearKernel::kPlain), math, "fused");
}

TEST(AttentionKernel, NamesParseAndUnknownOnesAreRejected) {
  EXPECT_EQ(ParseAttentionKernel("math"), AttentionKernel::kMath);
  EXPECT_EQ(ParseAttentionKernel("fused"), AttentionKernel::kFused);
  EXPECT_EQ(ParseAttentionKernel("auto"), AttentionKernel::kAuto);
  EXPECT_EQ(ParseAttentionKernel("tiled"), AttentionKernel::kTiled);
  EXPECT_STREQ(AttentionKernelName(AttentionKernel::kTiled), "tiled");
  EXPECT_STREQ(AttentionKernelName(AttentionKernel::kMath), "math");
  try {
    ParseAttentionKernel("flash", "--attention-kernel");
    FAIL() << "unknown kernel accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "--attention-kernel");
  }
  {
    const ScopedAttentionKernel scope(AttentionKernel::kMath);
    EXPECT_EQ(EffectiveAttentionKernel(), AttentionKernel::kMath);
  }
  EXPECT_EQ(CurrentAttentionKernel(), AttentionKernel::kAuto);
}

TEST(BlockSparseAttention, CausalEqualsDenseMaskedAttention) {
  torch::manual_seed(0);
  const int64_t b = 2, s = 3, n = 5, c = 16, heads = 2;
  Attention attn(c, heads, /*qk_norm=*/true, 1e-5, torch::TensorOptions());
  {
    torch::NoGradGuard g;
    for (auto& p : attn->parameters()) p.normal_(0, 0.5);
  }
  const torch::Tensor x = torch::randn({b, s * n, c});
  FrameLayout layout;
  layout.frames = s;
  layout.tokens_per_frame = n;
  layout.mode = GlobalAttentionMode::kCausal;
  torch::NoGradGuard g;
  const torch::Tensor ours = attn->forward(x, nullptr, &layout);
  // Dense reference with an (S N)^2 mask: query frame f sees key frames <= f.
  const int64_t d = c / heads;
  auto qkv = attn->qkv->forward(x).view({b, s * n, 3, heads, d}).permute({2, 0, 3, 1, 4});
  auto q = attn->q_norm->forward(qkv[0]), k = attn->k_norm->forward(qkv[1]), v = qkv[2];
  auto frame = torch::arange(s * n).div(n, "floor");
  auto allowed = frame.unsqueeze(1) >= frame.unsqueeze(0);
  auto scores = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(static_cast<double>(d));
  scores = scores.masked_fill(allowed.logical_not(), -std::numeric_limits<float>::infinity());
  auto ref = torch::matmul(torch::softmax(scores, -1), v).transpose(1, 2).reshape({b, s * n, c});
  ref = attn->proj->forward(ref);
  ExpectStrictClose(ours, ref, "block-sparse causal attention");
  // And full mode equals the unmasked computation.
  layout.mode = GlobalAttentionMode::kFull;
  auto full_ref = torch::matmul(torch::softmax(torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(double(d)), -1), v)
                      .transpose(1, 2)
                      .reshape({b, s * n, c});
  ExpectStrictClose(attn->forward(x, nullptr, &layout), attn->proj->forward(full_ref), "full attention");
}

}  // namespace
}  // namespace rrr
