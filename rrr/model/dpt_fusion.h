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
  torch::Tensor forward(const torch::Tensor& top, const torch::Tensor& lateral, int64_t out_h,
                        int64_t out_w) const;

  ResidualConvUnit res_conf_unit1{nullptr}, res_conf_unit2{nullptr};
  Conv2dLayer out_conv{nullptr};
};
TORCH_MODULE(FeatureFusionBlock);

// F.interpolate(x, size, mode="bilinear", align_corners=True).
torch::Tensor ResizeBilinearAlignCorners(const torch::Tensor& x, int64_t out_h, int64_t out_w);

}  // namespace rrr
