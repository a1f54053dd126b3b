// rrr/model/attention: multi-head self-attention with optional QK-norm and 2D RoPE, and the
// frame-structured attention of the cross-frame ("global") blocks.
//
// qkv = Linear(C, 3C) split into q, k, v of `heads` x head_dim; q_norm / k_norm (LayerNorm over
// head_dim) when enabled, then RoPE, then softmax(q k^T / sqrt(d)) v and proj. State-dict names
// are the official ones (qkv, q_norm, k_norm, proj).
//
// Global blocks see one sequence of S frames x N tokens. Modes:
//  * full: every token attends to every token;
//  * causal: frame f's queries attend to the keys of frames <= f. Computed block-sparse by
//    frame -- frame f's queries against the key prefix of f + 1 frames -- which is exact, needs
//    no (S N)^2 mask and keeps memory linear in S.
// With a KV cache the new frames' keys / values are appended to the cached context frames, and
// every new frame also sees all cached frames.
//
// Kernels (AttentionKernel): CPU float32 inference runs the query-tiled kernel of
// rrr/model/cpu_kernels.h (both cores, reused cache-sized score buffers, one pass over all frames
// of a causal clip). Elsewhere -- autograd, bf16 autocast, CUDA -- LibTorch >= 2 runs
// at::scaled_dot_product_attention (fused: flash / memory-efficient kernels on CUDA, the flash
// kernel on CPU), and 1.13, which has no fused attention, the math path: batched matrix products
// chunked over queries so that the score matrix stays bounded. Every kernel computes the
// frame-causal pattern block-sparse: frame f's queries against the key prefix of frames <= f, so
// no mask is ever built.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <string>

#include "rrr/model/head_layers.h"
#include "rrr/model/kv_cache.h"
#include "rrr/model/network_modes.h"
#include "rrr/model/rotary_embedding_2d.h"

namespace rrr {

// How a global block's sequence is made of frames.
struct FrameLayout {
  int64_t frames = 1;            // S new frames in the sequence
  int64_t tokens_per_frame = 1;  // N
  GlobalAttentionMode mode = GlobalAttentionMode::kFull;
  KVCacheLayer* cache = nullptr;  // context frames (all visible to every new frame), or null
};

// Which implementation computes softmax(q k^T / sqrt(d)) v.
enum class AttentionKernel {
  kAuto,   // tiled where it applies (CPU float32, no autograd), else fused on LibTorch >= 2, else math
  kMath,   // batched matrix products and softmax (every version)
  kFused,  // at::scaled_dot_product_attention; Error on LibTorch 1.x
  kTiled,  // CpuTiledAttention where it applies; elsewhere as kAuto
};
// Parses "auto", "math", "fused", "tiled" (InputError naming `field` otherwise) and names a kernel.
AttentionKernel ParseAttentionKernel(const std::string& name, const std::string& field = "attention_kernel");
const char* AttentionKernelName(AttentionKernel kernel);
// The kernel the process uses (default kAuto); benchmarks and tests switch it. Error when kFused is
// asked for on a LibTorch without it.
void SetAttentionKernel(AttentionKernel kernel);
AttentionKernel CurrentAttentionKernel();
// The kernel CPU float32 inference uses under the current setting (kAuto resolved: kTiled).
AttentionKernel EffectiveAttentionKernel();
// The kernel attention uses where gradients flow (training), under the current setting: kMath or
// kFused (the tiled kernel is inference-only).
AttentionKernel AutogradAttentionKernel();
// The kernel DotProductAttention uses for these tensors under the current setting.
AttentionKernel AttentionKernelFor(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v);

// Sets the kernel while it lives, and restores the previous one.
class ScopedAttentionKernel {
 public:
  explicit ScopedAttentionKernel(AttentionKernel kernel);
  ~ScopedAttentionKernel();
  ScopedAttentionKernel(const ScopedAttentionKernel&) = delete;
  ScopedAttentionKernel& operator=(const ScopedAttentionKernel&) = delete;

 private:
  AttentionKernel previous_;
};

// softmax(q k^T / sqrt(d)) v for q (BH, Lq, d), k / v (BH, Lk, d); k and v may be strided views
// (last dimension contiguous). Uses CurrentAttentionKernel().
torch::Tensor DotProductAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v);

class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int64_t dim, int64_t num_heads, bool qk_norm, double qk_norm_eps, const torch::TensorOptions& options);

  // x: (B, L, C). rope: table of N tokens or null (no RoPE). frames: null for per-sequence full
  // attention (local blocks, the camera encoder), or the frame layout of a global block (L = S N).
  torch::Tensor forward(const torch::Tensor& x, const RopeTable* rope, const FrameLayout* frames) const;

  int64_t num_heads() const { return num_heads_; }

  LinearLayer qkv{nullptr}, proj{nullptr};
  LayerNormLayer q_norm{nullptr}, k_norm{nullptr};  // null without QK-norm

 private:
  int64_t num_heads_;
};
TORCH_MODULE(Attention);

}  // namespace rrr
