// rrr/model/dpt_fusion: DPT residual conv units and feature fusion blocks.
#include "rrr/model/dpt_fusion.h"

#include <torch/torch.h>

#include <string>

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

torch::Tensor FeatureFusionBlockImpl::forward(const torch::Tensor& top, const torch::Tensor& lateral, int64_t out_h,
                                              int64_t out_w) const {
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

DptStageLayers::DptStageLayers(torch::nn::Module& head, int64_t dim_in, const std::vector<int>& oc,
                               const torch::TensorOptions& to) {
  auto projects = head.register_module("projects", torch::nn::ModuleList());
  for (int k = 0; k < 4; ++k) {
    projects_.push_back(Conv2dLayer(dim_in, oc[k], 1, 1, 0, true, to));
    projects->push_back(projects_.back());
  }
  auto resize = head.register_module("resize_layers", torch::nn::ModuleList());
  resize0_ = ConvTranspose2dLayer(oc[0], oc[0], 4, 4, to);
  resize1_ = ConvTranspose2dLayer(oc[1], oc[1], 2, 2, to);
  resize3_ = Conv2dLayer(oc[3], oc[3], 3, 2, 1, true, to);
  resize->push_back(resize0_);
  resize->push_back(resize1_);
  resize->push_back(torch::nn::Identity());
  resize->push_back(resize3_);
}

torch::Tensor DptStageLayers::Resize(int stage, const torch::Tensor& x) const {
  if (stage == 0) return resize0_->forward(x);
  if (stage == 1) return resize1_->forward(x);
  if (stage == 3) return resize3_->forward(x);
  return x;
}

std::vector<Conv2dLayer> RegisterStageAdapters(torch::nn::Module& scratch, const std::vector<int>& out_channels,
                                               int64_t features, const torch::TensorOptions& to) {
  std::vector<Conv2dLayer> adapters;
  for (int k = 0; k < 4; ++k) {
    adapters.push_back(scratch.register_module("layer" + std::to_string(k + 1) + "_rn",
                                               Conv2dLayer(out_channels[k], features, 3, 1, 1, false, to)));
  }
  return adapters;
}

std::vector<FeatureFusionBlock> RegisterFusionChain(torch::nn::Module& scratch, const std::string& suffix,
                                                    int64_t features, const torch::TensorOptions& to) {
  std::vector<FeatureFusionBlock> chain;
  for (int k = 0; k < 4; ++k) {
    chain.push_back(scratch.register_module("refinenet" + std::to_string(k + 1) + suffix,
                                            FeatureFusionBlock(features, /*has_residual=*/k < 3, to)));
  }
  return chain;
}

std::vector<std::vector<torch::Tensor>> DptInputChunks(const std::vector<torch::Tensor>& feats, int64_t image_h,
                                                       int64_t image_w, int64_t p, int64_t dim_in, int64_t chunk) {
  RRR_CHECK(feats.size() == 4) << "a DPT head takes four out-layer features, got " << feats.size();
  RRR_CHECK(image_h % p == 0 && image_w % p == 0)
      << "image size " << image_h << "x" << image_w << " is not a multiple of the patch size " << p;
  const int64_t B = feats[0].size(0), S = feats[0].size(1);
  const int64_t hw = (image_h / p) * (image_w / p);
  std::vector<torch::Tensor> flat;
  for (const torch::Tensor& f : feats) {
    RRR_CHECK(f.dim() == 4 && f.size(0) == B && f.size(1) == S && f.size(2) == hw && f.size(3) == dim_in)
        << "head feature of shape " << f.sizes() << ", expected (" << B << ", " << S << ", " << hw << ", " << dim_in
        << ")";
    flat.push_back(f.reshape({B * S, hw, dim_in}));
  }
  std::vector<std::vector<torch::Tensor>> chunks;
  for (int64_t n0 = 0; n0 < B * S; n0 += chunk) {
    const int64_t n1 = std::min<int64_t>(n0 + chunk, B * S);
    std::vector<torch::Tensor> part;
    for (const torch::Tensor& f : flat) part.push_back(f.slice(0, n0, n1));
    chunks.push_back(std::move(part));
  }
  return chunks;
}

torch::Tensor FuseRefineNetChain(const std::vector<FeatureFusionBlock>& chain, const std::vector<torch::Tensor>& rn) {
  torch::Tensor out = chain[3]->forward(rn[3], torch::Tensor(), rn[2].size(2), rn[2].size(3));
  out = chain[2]->forward(out, rn[2], rn[1].size(2), rn[1].size(3));
  out = chain[1]->forward(out, rn[1], rn[0].size(2), rn[0].size(3));
  return chain[0]->forward(out, rn[0], 0, 0);
}

}  // namespace rrr
