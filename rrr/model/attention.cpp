// rrr/model/attention: QK-norm / RoPE attention, full and block-sparse frame-causal.
#include "rrr/model/attention.h"

#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "rrr/core/error.h"
#include "rrr/model/cpu_kernels.h"
#include "rrr/model/torch_compat.h"

namespace rrr {
namespace {

// Score-matrix budget per chunk of queries (elements): bounds the transient memory of long
// global sequences (DA3-Large, 16 frames of 973 tokens: 16 heads x 15.6k keys).
constexpr int64_t kMaxScoreElements = int64_t{1} << 25;

std::atomic<AttentionKernel> g_kernel{AttentionKernel::kAuto};

torch::Tensor MathAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
  const int64_t bh = q.size(0), lq = q.size(1), lk = k.size(1), d = q.size(2);
  const double scale = 1.0 / std::sqrt(static_cast<double>(d));
  const int64_t chunk = std::max<int64_t>(1, kMaxScoreElements / std::max<int64_t>(1, bh * lk));
  const torch::Tensor kt = k.transpose(1, 2);
  if (chunk >= lq) {
    return torch::bmm(torch::softmax(torch::bmm(q * scale, kt), -1), v);
  }
  torch::Tensor out = torch::empty({bh, lq, v.size(2)}, q.options());
  for (int64_t s = 0; s < lq; s += chunk) {
    const int64_t n = std::min(chunk, lq - s);
    const torch::Tensor qs = q.narrow(1, s, n);
    out.narrow(1, s, n).copy_(torch::bmm(torch::softmax(torch::bmm(qs * scale, kt), -1), v));
  }
  return out;
}

torch::Tensor FusedAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
#if RRR_TORCH_AT_LEAST(2, 0)
  // The fused kernels take (batch, heads, L, d): the flattened batch-heads become the heads of one
  // batch (a view; the strided cache keys keep their layout).
  return at::scaled_dot_product_attention(q.unsqueeze(0), k.unsqueeze(0), v.unsqueeze(0)).squeeze(0);
#else
  RRR_CHECK(false) << "fused attention needs LibTorch >= 2.0 (this is " << torch_compat::TorchVersion() << ")";
  return {};
#endif
}

}  // namespace

AttentionKernel ParseAttentionKernel(const std::string& name, const std::string& field) {
  if (name == "auto") return AttentionKernel::kAuto;
  if (name == "math") return AttentionKernel::kMath;
  if (name == "fused") return AttentionKernel::kFused;
  if (name == "tiled") return AttentionKernel::kTiled;
  throw InputError("option", field, "unknown attention kernel '" + name + "'", "auto, math, fused or tiled");
}

const char* AttentionKernelName(AttentionKernel kernel) {
  switch (kernel) {
    case AttentionKernel::kMath: return "math";
    case AttentionKernel::kFused: return "fused";
    case AttentionKernel::kTiled: return "tiled";
    default: return "auto";
  }
}

void SetAttentionKernel(AttentionKernel kernel) {
  if (kernel == AttentionKernel::kFused && !torch_compat::kHasFusedAttention) {
    throw Error("the fused attention kernel needs LibTorch >= 2.0; this build has " + torch_compat::TorchVersion());
  }
  g_kernel.store(kernel);
}

AttentionKernel CurrentAttentionKernel() { return g_kernel.load(); }

AttentionKernel EffectiveAttentionKernel() {
  const AttentionKernel kernel = g_kernel.load();
  return kernel == AttentionKernel::kAuto ? AttentionKernel::kTiled : kernel;
}

AttentionKernel AutogradAttentionKernel() {
  const AttentionKernel kernel = g_kernel.load();
  if (kernel == AttentionKernel::kMath || kernel == AttentionKernel::kFused) return kernel;
  return torch_compat::kHasFusedAttention ? AttentionKernel::kFused : AttentionKernel::kMath;
}

AttentionKernel AttentionKernelFor(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
  const AttentionKernel kernel = g_kernel.load();
  if (kernel != AttentionKernel::kMath && kernel != AttentionKernel::kFused && CpuTiledAttentionApplies(q, k, v)) {
    return AttentionKernel::kTiled;
  }
  return AutogradAttentionKernel();
}

ScopedAttentionKernel::ScopedAttentionKernel(AttentionKernel kernel) : previous_(CurrentAttentionKernel()) {
  SetAttentionKernel(kernel);
}
ScopedAttentionKernel::~ScopedAttentionKernel() { g_kernel.store(previous_); }

torch::Tensor DotProductAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
  switch (AttentionKernelFor(q, k, v)) {
    case AttentionKernel::kFused: return FusedAttention(q, k, v);
    case AttentionKernel::kTiled: return CpuTiledAttention(q, k, v);
    default: return MathAttention(q, k, v);
  }
}

AttentionImpl::AttentionImpl(int64_t dim, int64_t num_heads, bool qk_norm, double qk_norm_eps,
                             const torch::TensorOptions& options)
    : num_heads_(num_heads) {
  RRR_CHECK(dim % num_heads == 0) << "dim " << dim << " not divisible by " << num_heads << " heads";
  qkv = register_module("qkv", LinearLayer(dim, 3 * dim, options));
  if (qk_norm) {
    q_norm = register_module("q_norm", LayerNormLayer(dim / num_heads, qk_norm_eps, options));
    k_norm = register_module("k_norm", LayerNormLayer(dim / num_heads, qk_norm_eps, options));
  }
  proj = register_module("proj", LinearLayer(dim, dim, options));
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& x, const RopeTable* rope, const FrameLayout* frames) const {
  const int64_t b = x.size(0), l = x.size(1), c = x.size(2);
  const int64_t h = num_heads_, d = c / h;
  // (B, L, 3, H, d) -> (3, B, H, L, d)
  const torch::Tensor qkv_all = qkv->forward(x).view({b, l, 3, h, d}).permute({2, 0, 3, 1, 4});
  torch::Tensor q = qkv_all[0], k = qkv_all[1], v = qkv_all[2];
  if (q_norm) {
    q = q_norm->forward(q);
    k = k_norm->forward(k);
  }
  if (rope != nullptr && rope->defined()) {
    if (frames != nullptr) {  // (B, H, S, N, d): the table is per frame
      const int64_t s = frames->frames, n = frames->tokens_per_frame;
      q = ApplyRope(q.reshape({b, h, s, n, d}), *rope).view({b, h, l, d});
      k = ApplyRope(k.reshape({b, h, s, n, d}), *rope).view({b, h, l, d});
    } else {
      q = ApplyRope(q, *rope);
      k = ApplyRope(k, *rope);
    }
  }
  q = q.reshape({b * h, l, d});
  k = k.reshape({b * h, l, d});
  v = v.reshape({b * h, l, d});

  torch::Tensor out;
  if (frames == nullptr) {
    out = DotProductAttention(q, k, v);
  } else {
    const int64_t s = frames->frames, n = frames->tokens_per_frame;
    RRR_CHECK(s * n == l) << "sequence of " << l << " tokens is not " << s << " frames x " << n;
    torch::Tensor keys = k, values = v;
    int64_t context = 0;  // cached tokens visible to every new frame
    if (frames->cache != nullptr) {
      context = frames->cache->held_tokens();
      std::tie(keys, values) = frames->cache->Stage(k, v);
    }
    if (frames->mode == GlobalAttentionMode::kFull || s == 1) {
      out = DotProductAttention(q, keys, values);
    } else if (AttentionKernelFor(q, keys, values) == AttentionKernel::kTiled) {
      out = CpuTiledAttention(q, keys, values, CausalFrames{n, context});  // all frames in one pass
    } else {
      out = torch::empty({b * h, l, d}, q.options());
      for (int64_t f = 0; f < s; ++f) {
        const int64_t visible = context + (f + 1) * n;
        out.narrow(1, f * n, n)
            .copy_(
                DotProductAttention(q.narrow(1, f * n, n), keys.narrow(1, 0, visible), values.narrow(1, 0, visible)));
      }
    }
  }
  // (BH, L, d) -> (B, L, C)
  out = out.view({b, h, l, d}).transpose(1, 2).reshape({b, l, c});
  return proj->forward(out);
}

}  // namespace rrr
