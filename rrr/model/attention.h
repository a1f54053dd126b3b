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
// every new frame also sees all cached frames. LibTorch >= 2 uses at::scaled_dot_product_attention
// for the products; 1.13 (no fused attention) uses batched matrix products, chunked over
// queries so that the score matrix stays bounded.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include "rrr/model/head_layers.h"
#include "rrr/model/kv_cache.h"
#include "rrr/model/rotary_embedding_2d.h"

namespace rrr {

enum class GlobalAttentionMode { kFull, kCausal };

// How a global block's sequence is made of frames.
struct FrameLayout {
  int64_t frames = 1;            // S new frames in the sequence
  int64_t tokens_per_frame = 1;  // N
  GlobalAttentionMode mode = GlobalAttentionMode::kFull;
  KVCacheLayer* cache = nullptr;  // context frames (all visible to every new frame), or null
};

// softmax(q k^T / sqrt(d)) v for q (BH, Lq, d), k / v (BH, Lk, d); k and v may be strided views.
torch::Tensor DotProductAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v);

class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int64_t dim, int64_t num_heads, bool qk_norm, double qk_norm_eps,
                const torch::TensorOptions& options);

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
