// rrr/model/patch_embed: images -> patch tokens.
#include "rrr/model/patch_embed.h"

#include <torch/torch.h>

namespace rrr {

PatchEmbedImpl::PatchEmbedImpl(int64_t patch_size, int64_t in_channels, int64_t embed_dim,
                               const torch::TensorOptions& options) {
  proj = register_module("proj", Conv2dLayer(in_channels, embed_dim, patch_size, patch_size, 0, true, options));
}

torch::Tensor PatchEmbedImpl::forward(const torch::Tensor& images) const {
  return proj->forward(images).flatten(2).transpose(1, 2);  // (N, C, h, w) -> (N, h*w, C)
}

}  // namespace rrr
