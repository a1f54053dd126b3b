// tests/model/cpu_kernels_test: the oneDNN and row-split linear layers and the query-tiled attention equal
// LibTorch's own ops at the strict parity tolerance (odd sizes, strided keys, frame-causal with a
// cached context), run on two intra-op threads under the caller's grad / inference mode, and step
// aside wherever autograd or another dtype needs LibTorch's ops.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>

#include "rrr/core/error.h"
#include "rrr/model/attention.h"
#include "rrr/model/cpu_kernels.h"
#include "rrr/model/torch_compat.h"
#include "tests/model/parity_util.h"

namespace rrr {
namespace {

using testing::ExpectStrictClose;

// Two intra-op threads for the test's scope (the test programs start with one).
class TwoThreads : public ::testing::Test {
 protected:
  void SetUp() override {
    previous_ = at::get_num_threads();
    at::set_num_threads(2);
    torch::manual_seed(7);
  }
  void TearDown() override { at::set_num_threads(previous_); }
  int previous_ = 1;
};

torch::Tensor ReferenceAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                 const CausalFrames& causal) {
  torch::Tensor scores = torch::bmm(q * (1.0 / std::sqrt(static_cast<double>(q.size(2)))), k.transpose(1, 2));
  if (causal.tokens_per_frame > 0) {
    const int64_t n = causal.tokens_per_frame;
    const torch::Tensor query_frame = torch::arange(q.size(1)).div(n, "floor");
    const torch::Tensor visible = causal.context_tokens + (query_frame + 1) * n;  // keys seen per query
    const torch::Tensor masked = torch::arange(k.size(1)).unsqueeze(0) >= visible.unsqueeze(1);
    scores = scores.masked_fill(masked.unsqueeze(0), -std::numeric_limits<float>::infinity());
  }
  return torch::bmm(torch::softmax(scores, -1), v);
}

TEST_F(TwoThreads, SplitLinearEqualsTorchLinear) {
  torch::NoGradGuard no_grad;
  for (const auto& [rows, in, out] :
       {std::tuple<int64_t, int64_t, int64_t>{301, 96, 130}, {64, 33, 17}, {63, 40, 40}, {7, 16, 8}, {1, 24, 12}}) {
    const torch::Tensor x = torch::randn({1, rows, in}), w = torch::randn({out, in}) / std::sqrt(double(in));
    const torch::Tensor b = torch::randn({out});
    ASSERT_TRUE(CpuLinearApplies(x, w));
    const std::string what = std::to_string(rows) + "x" + std::to_string(in) + "->" + std::to_string(out);
    ExpectStrictClose(CpuSplitLinear(x, w, b), torch::linear(x, w, b), what);
    ExpectStrictClose(CpuSplitLinear(x, w, torch::Tensor()), torch::linear(x, w), what + " without bias");
    // A non-contiguous input (a transposed view) is handled too.
    const torch::Tensor xt = torch::randn({in, rows}).t();
    ExpectStrictClose(CpuSplitLinear(xt, w, b), torch::linear(xt, w, b), what + " strided input");
  }
}

TEST_F(TwoThreads, SplitLinearRunsUnderTheCallersGradAndInferenceMode) {
  // Parameters that require grad, under NoGradGuard: OpenMP workers must not see grad mode on.
  const torch::Tensor w = torch::randn({64, 32}).requires_grad_(), b = torch::randn({64}).requires_grad_();
  const torch::Tensor x = torch::randn({200, 32});
  torch::Tensor expected;
  {
    torch::NoGradGuard no_grad;
    expected = torch::linear(x, w, b);
    ASSERT_TRUE(CpuLinearApplies(x, w));
    ExpectStrictClose(CpuSplitLinear(x, w, b), expected, "under NoGradGuard");
  }
  {
    c10::InferenceMode inference;
    const torch::Tensor xi = torch::randn({200, 32});
    ExpectStrictClose(CpuSplitLinear(xi, w, b), torch::linear(xi, w, b), "under InferenceMode");
    const torch::Tensor q = torch::randn({4, 50, 8}), k = torch::randn({4, 70, 8}), v = torch::randn({4, 70, 8});
    ExpectStrictClose(CpuTiledAttention(q, k, v), ReferenceAttention(q, k, v, {}), "attention under InferenceMode");
  }
  // With autograd on, the split path does not apply (its out= products cannot be differentiated).
  EXPECT_FALSE(CpuLinearApplies(x, w));
  EXPECT_FALSE(CpuTiledAttentionApplies(x.unsqueeze(0).requires_grad_(), x.unsqueeze(0), x.unsqueeze(0)));
  // Other dtypes take LibTorch's ops.
  torch::NoGradGuard no_grad;
  EXPECT_FALSE(CpuLinearApplies(x.to(torch::kBFloat16), w.to(torch::kBFloat16)));
  EXPECT_FALSE(CpuLinearApplies(x.to(torch::kDouble), w.to(torch::kDouble)));
  SetCpuLinearKernel(CpuLinearKernel::kPlain);
  EXPECT_FALSE(CpuLinearApplies(x, w));
  SetCpuLinearKernel(CpuLinearKernel::kOneDnn);
  // A scope that needs the autograd ops' rounding without autograd (activation checkpointing).
  const torch::Tensor q = torch::randn({2, 5, 8});
  ASSERT_TRUE(CpuLinearApplies(x, w));
  {
    const CpuInferenceKernelsOff off;
    EXPECT_FALSE(CpuLinearApplies(x, w));
    EXPECT_FALSE(CpuTiledAttentionApplies(q, q, q));
  }
  EXPECT_TRUE(CpuLinearApplies(x, w));
  EXPECT_TRUE(CpuTiledAttentionApplies(q, q, q));
}

TEST_F(TwoThreads, OneDnnLinearEqualsTorchLinear) {
  if (!OneDnnAvailable()) {
    GTEST_SKIP() << "oneDNN linear layers are off on LibTorch " << torch_compat::TorchVersion()
                 << (torch_compat::kOneDnnLinearVerified ? " (built without oneDNN)"
                                                         : " (wrong results there; see torch_compat.h)");
  }
  torch::NoGradGuard no_grad;
  for (const auto& [rows, in, out] : {std::tuple<int64_t, int64_t, int64_t>{301, 96, 130},
                                      {973, 256, 1024},
                                      {64, 33, 17},
                                      {16, 40, 40},
                                      {1, 24, 12}}) {
    const torch::Tensor x = torch::randn({2, rows, in}), w = torch::randn({out, in}) / std::sqrt(double(in));
    const torch::Tensor b = torch::randn({out});
    const std::string what = std::to_string(rows) + "x" + std::to_string(in) + "->" + std::to_string(out);
    const torch::Tensor y = OneDnnLinear(x, w, b);
    EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, rows, out})) << what;
    EXPECT_TRUE(y.is_contiguous()) << what;
    ExpectStrictClose(y, torch::linear(x, w, b), what);
    ExpectStrictClose(OneDnnLinear(x, w, torch::Tensor()), torch::linear(x, w), what + " without bias");
    const torch::Tensor xt = torch::randn({in, rows}).t();
    ExpectStrictClose(OneDnnLinear(xt, w, b), torch::linear(xt, w, b), what + " strided input");
  }
  // The default dispatch: oneDNN for enough rows, the split product for a few.
  EXPECT_EQ(EffectiveCpuLinearKernel(1000), CpuLinearKernel::kOneDnn);
  EXPECT_EQ(EffectiveCpuLinearKernel(3), CpuLinearKernel::kSplit);
  const torch::Tensor x = torch::randn({3, 20}), w = torch::randn({5, 20}), b = torch::randn({5});
  ExpectStrictClose(CpuLinear(x, w, b), torch::linear(x, w, b), "three rows");
}

TEST(CpuLinearKernel, NamesParseAndUnknownOnesAreRejected) {
  for (const CpuLinearKernel k : {CpuLinearKernel::kOneDnn, CpuLinearKernel::kSplit, CpuLinearKernel::kPlain}) {
    EXPECT_EQ(ParseCpuLinearKernel(CpuLinearKernelName(k), "linear"), k);
  }
  EXPECT_THROW(ParseCpuLinearKernel("mkl", "--linear"), InputError);
  // Without a verified oneDNN the default is the split product.
  if (!OneDnnAvailable()) {
    EXPECT_EQ(EffectiveCpuLinearKernel(1000), CpuLinearKernel::kSplit);
  }
}

TEST_F(TwoThreads, TiledAttentionEqualsTheMathComputation) {
  torch::NoGradGuard no_grad;
  // Full attention, several tiles per head (the key count forces the smallest tile).
  for (const auto& [bh, lq, lk] : {std::tuple<int64_t, int64_t, int64_t>{6, 301, 301}, {3, 37, 70000}, {5, 1, 9}}) {
    const torch::Tensor q = torch::randn({bh, lq, 16}), k = torch::randn({bh, lk, 16}), v = torch::randn({bh, lk, 16});
    ExpectStrictClose(CpuTiledAttention(q, k, v), ReferenceAttention(q, k, v, {}),
                      "full " + std::to_string(lq) + " x " + std::to_string(lk));
  }
  // Frame-causal with a cached context, keys and values strided views of a larger buffer (as the
  // KV cache stages them), queries a strided slice.
  const int64_t bh = 4, n = 23, frames = 3, context = 2 * n, d = 8;
  const torch::Tensor storage_k = torch::randn({bh, 200, d}), storage_v = torch::randn({bh, 200, d});
  const torch::Tensor k = storage_k.narrow(1, 0, context + frames * n),
                      v = storage_v.narrow(1, 0, context + frames * n);
  const torch::Tensor q = torch::randn({bh, 2 * frames * n, d}).narrow(1, 5, frames * n);
  const CausalFrames causal{n, context};
  ExpectStrictClose(CpuTiledAttention(q, k, v, causal), ReferenceAttention(q, k, v, causal), "frame-causal");
  // A wrong frame structure is an error, not a silent misread.
  EXPECT_THROW(CpuTiledAttention(q, k, v, CausalFrames{n + 1, context}), std::exception);
  EXPECT_THROW(CpuTiledAttention(q, k.narrow(1, 0, context), v.narrow(1, 0, context), causal), std::exception);
}

TEST(AttentionKernelChoice, TiledForCpuInferenceLibTorchOpsForAutograd) {
  const torch::Tensor q = torch::randn({2, 5, 4}), k = torch::randn({2, 6, 4}), v = torch::randn({2, 6, 4});
  const AttentionKernel autograd_kernel =
      torch_compat::kHasFusedAttention ? AttentionKernel::kFused : AttentionKernel::kMath;
  {
    torch::NoGradGuard no_grad;
    EXPECT_EQ(AttentionKernelFor(q, k, v), AttentionKernel::kTiled);
    EXPECT_EQ(AttentionKernelFor(q.to(torch::kDouble), k.to(torch::kDouble), v.to(torch::kDouble)), autograd_kernel);
    const ScopedAttentionKernel math(AttentionKernel::kMath);
    EXPECT_EQ(AttentionKernelFor(q, k, v), AttentionKernel::kMath);
  }
  const torch::Tensor qg = q.clone().requires_grad_();
  EXPECT_EQ(AttentionKernelFor(qg, k, v), autograd_kernel);
  const ScopedAttentionKernel tiled(AttentionKernel::kTiled);
  EXPECT_EQ(AttentionKernelFor(qg, k, v), autograd_kernel);  // tiled is inference-only
  EXPECT_EQ(EffectiveAttentionKernel(), AttentionKernel::kTiled);
  EXPECT_EQ(AutogradAttentionKernel(), autograd_kernel);
}

}  // namespace
}  // namespace rrr
