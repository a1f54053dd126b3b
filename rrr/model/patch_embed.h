// rrr/model/patch_embed: the ViT patch embedding, a Conv2d(3, C, k = s = patch) ("patch_embed.proj").
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include "rrr/model/head_layers.h"

namespace rrr {

class PatchEmbedImpl : public torch::nn::Module {
 public:
  PatchEmbedImpl(int64_t patch_size, int64_t in_channels, int64_t embed_dim, const torch::TensorOptions& options);
  // images (N, 3, H, W), H and W multiples of the patch size -> (N, h*w, C), patches row-major.
  torch::Tensor forward(const torch::Tensor& images) const;
  Conv2dLayer proj{nullptr};
};
TORCH_MODULE(PatchEmbed);

}  // namespace rrr
