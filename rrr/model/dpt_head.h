// rrr/model/dpt_head: DA3's single-output DPT head with its sky head (DA3-Metric, DA3-Mono).
//
// Input: the four out-layer patch features (B, S, h*w, dim_in) of a backbone with cat_token off.
// Per frame, as the official dpt.py with norm_type "idt" and pos_embed off: 1x1 projections to
// out_channels[k] -> resize (ConvT x4, ConvT x2, identity, 3x3 stride-2 conv) -> layer{k}_rn ->
// one RefineNet chain up to 8h x 8w -> output_conv1 (features -> features/2) -> bilinear
// (align_corners) to H x W -> two heads on the same neck:
//   output_conv2     (3x3 -> last_features, ReLU, 1x1 -> 1): depth = exp(logit);
//   sky_output_conv2 (the same shape):                       sky = relu(logit).
// No LayerNorm and no UV position embedding (the DualDPT head has both). Module names follow the
// official state dict relative to `head.`: projects.K, resize_layers.{0,1,3}, scratch.layerK_rn,
// scratch.refinenetK.*, scratch.output_conv1, scratch.output_conv2.{0,2},
// scratch.sky_output_conv2.{0,2}.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <vector>

#include "rrr/model/dpt_fusion.h"
#include "rrr/model/dual_dpt_head.h"
#include "rrr/model/head_layers.h"

namespace rrr {

struct DptOutput {
  torch::Tensor depth;  // (B, S, H, W) exp of the depth logit (before any sky handling)
  torch::Tensor sky;    // (B, S, H, W) relu of the sky logit (sky where >= 0.3)
};

// The `scratch` submodule of the DPT head.
class DptSingleScratchImpl : public torch::nn::Module {
 public:
  DptSingleScratchImpl(const DualDptOptions& options, const torch::TensorOptions& tensor_options);

  std::vector<Conv2dLayer> layer_rn;          // layer1_rn .. layer4_rn
  std::vector<FeatureFusionBlock> refinenet;  // refinenet1 .. refinenet4
  Conv2dLayer output_conv1{nullptr};
  MainOutput output_conv2{nullptr};
  MainOutput sky_output_conv2{nullptr};
};
TORCH_MODULE(DptSingleScratch);

class DptHeadImpl : public torch::nn::Module {
 public:
  // Uses options.features, out_channels, last_features, dim_in, patch_size and frame_chunk.
  explicit DptHeadImpl(const DualDptOptions& options, const torch::TensorOptions& tensor_options = {});

  // feats: the four (B, S, h*w, dim_in) out-layer features; image_h x image_w: the input size.
  DptOutput forward(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w) const;

  const DualDptOptions& options() const { return options_; }

 private:
  DptOutput ForwardFrames(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w) const;

  DualDptOptions options_;
  DptStageLayers stages_;
  DptSingleScratch scratch_{nullptr};
};
TORCH_MODULE(DptHead);

}  // namespace rrr
