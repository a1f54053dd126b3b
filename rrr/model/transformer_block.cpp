// rrr/model/transformer_block: LayerScale, MLP and the pre-norm ViT block.
#include "rrr/model/transformer_block.h"

#include <torch/torch.h>

namespace rrr {

LayerScaleImpl::LayerScaleImpl(int64_t dim, const torch::TensorOptions& options) {
  gamma = register_parameter("gamma", torch::empty({dim}, options));
}

MlpImpl::MlpImpl(int64_t in_features, int64_t hidden_features, int64_t out_features,
                 const torch::TensorOptions& options) {
  fc1 = register_module("fc1", LinearLayer(in_features, hidden_features, options));
  fc2 = register_module("fc2", LinearLayer(hidden_features, out_features, options));
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) const {
  return fc2->forward(torch::gelu(fc1->forward(x)));  // default approximate="none": erf GELU
}

BlockImpl::BlockImpl(const BlockOptions& o, const torch::TensorOptions& to) {
  norm1 = register_module("norm1", LayerNormLayer(o.dim, o.norm_eps, to));
  attn = register_module("attn", Attention(o.dim, o.num_heads, o.qk_norm, o.qk_norm_eps, to));
  ls1 = register_module("ls1", LayerScale(o.dim, to));
  norm2 = register_module("norm2", LayerNormLayer(o.dim, o.norm_eps, to));
  mlp = register_module("mlp", Mlp(o.dim, o.mlp_hidden, o.dim, to));
  ls2 = register_module("ls2", LayerScale(o.dim, to));
}

torch::Tensor BlockImpl::forward(const torch::Tensor& x, const RopeTable* rope, const FrameLayout* frames) const {
  torch::Tensor y = x + ls1->forward(attn->forward(norm1->forward(x), rope, frames));
  return y + ls2->forward(mlp->forward(norm2->forward(y)));
}

}  // namespace rrr
