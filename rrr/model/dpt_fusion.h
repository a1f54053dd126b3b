// rrr/model/dpt_fusion: the DPT RefineNet pieces shared by both DualDPT fusion chains.
//
// ResidualConvUnit: conv2(relu(conv1(relu(x)))) + x with 3x3 biased convs (non-inplace ReLU,
// so the skip adds the *un*-activated input). FeatureFusionBlock: y = x0 (+ RCU1(x1) when it
// has a lateral input), y = RCU2(y), bilinear resize (align_corners=True) to the given size
// (or x2), then a 1x1 out_conv. Parameter names are the official ones (resConfUnit1/2.conv1/2,
// out_conv) so the blocks load straight from checkpoints.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <string>
#include <vector>

#include "rrr/model/head_layers.h"

namespace rrr {

class ResidualConvUnitImpl : public torch::nn::Module {
 public:
  ResidualConvUnitImpl(int64_t features, const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;

  Conv2dLayer conv1{nullptr}, conv2{nullptr};
};
TORCH_MODULE(ResidualConvUnit);

class FeatureFusionBlockImpl : public torch::nn::Module {
 public:
  // has_residual: whether the block takes a lateral input (false only for refinenet4).
  FeatureFusionBlockImpl(int64_t features, bool has_residual, const torch::TensorOptions& options);

  // top: the coarser path; lateral: the same-scale skip (undefined for refinenet4); out_h/out_w:
  // the target size, or <= 0 to double the input size.
  torch::Tensor forward(const torch::Tensor& top, const torch::Tensor& lateral, int64_t out_h, int64_t out_w) const;

  ResidualConvUnit res_conf_unit1{nullptr}, res_conf_unit2{nullptr};
  Conv2dLayer out_conv{nullptr};
};
TORCH_MODULE(FeatureFusionBlock);

// F.interpolate(x, size, mode="bilinear", align_corners=True).
torch::Tensor ResizeBilinearAlignCorners(const torch::Tensor& x, int64_t out_h, int64_t out_w);

// The per-stage layers in front of both DPT heads' fusion, registered on the head under the official
// names: `projects.K` (1x1, dim_in -> out_channels[K]) and `resize_layers.K` (K = 0: ConvT x4,
// 1: ConvT x2, 2: identity, 3: 3x3 stride-2 conv), relative to the patch grid.
class DptStageLayers {
 public:
  DptStageLayers() = default;
  DptStageLayers(torch::nn::Module& head, int64_t dim_in, const std::vector<int>& out_channels,
                 const torch::TensorOptions& options);
  torch::Tensor Project(int stage, const torch::Tensor& x) const { return projects_[stage]->forward(x); }
  torch::Tensor Resize(int stage, const torch::Tensor& x) const;

 private:
  std::vector<Conv2dLayer> projects_;
  ConvTranspose2dLayer resize0_{nullptr}, resize1_{nullptr};
  Conv2dLayer resize3_{nullptr};
};

// `scratch.layer1_rn` .. `layer4_rn` (3x3, no bias, out_channels[K] -> features), registered on `scratch`.
std::vector<Conv2dLayer> RegisterStageAdapters(torch::nn::Module& scratch, const std::vector<int>& out_channels,
                                               int64_t features, const torch::TensorOptions& options);
// `scratch.refinenet1<suffix>` .. `refinenet4<suffix>` (refinenet4 without a lateral input).
std::vector<FeatureFusionBlock> RegisterFusionChain(torch::nn::Module& scratch, const std::string& suffix,
                                                    int64_t features, const torch::TensorOptions& options);
// The four (B, S, h*w, dim_in) out-layer features of a DPT head's input, checked against the image
// size, as frame chunks: chunks[c][k] is feature k of frames [c * chunk, (c + 1) * chunk) of B * S.
std::vector<std::vector<torch::Tensor>> DptInputChunks(const std::vector<torch::Tensor>& feats, int64_t image_h,
                                                       int64_t image_w, int64_t patch_size, int64_t dim_in,
                                                       int64_t chunk);

// The top-down fusion of the adapted stages rn[0..3]: refinenet4(rn3) to rn2's size, then 3, 2 with
// their laterals to the next size, refinenet1 doubling to 8h x 8w.
torch::Tensor FuseRefineNetChain(const std::vector<FeatureFusionBlock>& chain, const std::vector<torch::Tensor>& rn);

}  // namespace rrr
