// rrr/model/dpt_fusion: DPT residual conv units and feature fusion blocks.
#include "rrr/model/dpt_fusion.h"

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

torch::Tensor ResizeBilinearAlignCorners(const torch::Tensor& x, int64_t out_h, int64_t out_w) {
  return torch::upsample_bilinear2d(x, {out_h, out_w}, /*align_corners=*/true);
}

ResidualConvUnitImpl::ResidualConvUnitImpl(int64_t features, const torch::TensorOptions& options) {
  conv1 = register_module("conv1", Conv2dLayer(features, features, 3, 1, 1, true, options));
  conv2 = register_module("conv2", Conv2dLayer(features, features, 3, 1, 1, true, options));
}

torch::Tensor ResidualConvUnitImpl::forward(const torch::Tensor& x) const {
  torch::Tensor out = conv1->forward(torch::relu(x));
  out = conv2->forward(out.relu_());
  return out.add_(x);
}

FeatureFusionBlockImpl::FeatureFusionBlockImpl(int64_t features, bool has_residual,
                                               const torch::TensorOptions& options) {
  if (has_residual) res_conf_unit1 = register_module("resConfUnit1", ResidualConvUnit(features, options));
  res_conf_unit2 = register_module("resConfUnit2", ResidualConvUnit(features, options));
  out_conv = register_module("out_conv", Conv2dLayer(features, features, 1, 1, 0, true, options));
}

torch::Tensor FeatureFusionBlockImpl::forward(const torch::Tensor& top, const torch::Tensor& lateral,
                                              int64_t out_h, int64_t out_w) const {
  torch::Tensor y = top;
  if (res_conf_unit1 && lateral.defined()) y = y + res_conf_unit1->forward(lateral);
  y = res_conf_unit2->forward(y);
  if (out_h <= 0 || out_w <= 0) {
    out_h = y.size(2) * 2;
    out_w = y.size(3) * 2;
  }
  y = ResizeBilinearAlignCorners(y, out_h, out_w);
  return out_conv->forward(y);
}

}  // namespace rrr
