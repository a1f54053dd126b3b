// rrr/model/transformer_block: the pre-norm ViT block of DINOv2 / DA3 (and DA3's camera encoder).
//
//   x = x + ls1(attn(norm1(x)));  x = x + ls2(mlp(norm2(x)))
// with LayerScale (x * gamma), an MLP fc1 -> exact (erf) GELU -> fc2, and Attention (optional
// QK-norm and RoPE). Names are the official ones: norm1, attn.{qkv,q_norm,k_norm,proj}, ls1.gamma,
// norm2, mlp.{fc1,fc2}, ls2.gamma.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include "rrr/model/attention.h"
#include "rrr/model/head_layers.h"

namespace rrr {

class LayerScaleImpl : public torch::nn::Module {
 public:
  LayerScaleImpl(int64_t dim, const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const { return x * gamma; }
  torch::Tensor gamma;
};
TORCH_MODULE(LayerScale);

// fc1 -> GELU (erf) -> fc2.
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int64_t in_features, int64_t hidden_features, int64_t out_features, const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;
  LinearLayer fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(Mlp);

struct BlockOptions {
  int64_t dim = 1024;
  int64_t num_heads = 16;
  int64_t mlp_hidden = 4096;
  bool qk_norm = false;
  double norm_eps = 1e-6;     // norm1 / norm2
  double qk_norm_eps = 1e-5;  // q_norm / k_norm
};

class BlockImpl : public torch::nn::Module {
 public:
  BlockImpl(const BlockOptions& options, const torch::TensorOptions& tensor_options);
  // See AttentionImpl::forward for rope and frames.
  torch::Tensor forward(const torch::Tensor& x, const RopeTable* rope = nullptr,
                        const FrameLayout* frames = nullptr) const;

  LayerNormLayer norm1{nullptr}, norm2{nullptr};
  Attention attn{nullptr};
  LayerScale ls1{nullptr}, ls2{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(Block);

}  // namespace rrr
