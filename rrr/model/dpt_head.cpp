// rrr/model/dpt_head: DA3 DPT (single output + sky), the official dpt.py forward step by step.
#include "rrr/model/dpt_head.h"

#include <torch/torch.h>

#include <string>

#include "rrr/core/error.h"

namespace rrr {

DptSingleScratchImpl::DptSingleScratchImpl(const DualDptOptions& o, const torch::TensorOptions& to) {
  const int64_t f = o.features;
  for (int k = 0; k < 4; ++k) {
    layer_rn.push_back(register_module("layer" + std::to_string(k + 1) + "_rn",
                                       Conv2dLayer(o.out_channels[k], f, 3, 1, 1, false, to)));
  }
  for (int k = 0; k < 4; ++k) {
    refinenet.push_back(
        register_module("refinenet" + std::to_string(k + 1), FeatureFusionBlock(f, /*has_residual=*/k < 3, to)));
  }
  output_conv1 = register_module("output_conv1", Conv2dLayer(f, f / 2, 3, 1, 1, true, to));
  output_conv2 = register_module("output_conv2", MainOutput(f, o.last_features, to, /*channels=*/1));
  sky_output_conv2 = register_module("sky_output_conv2", MainOutput(f, o.last_features, to, /*channels=*/1));
}

DptHeadImpl::DptHeadImpl(const DualDptOptions& options, const torch::TensorOptions& to) : options_(options) {
  options_.Check();
  const std::vector<int>& oc = options_.out_channels;
  auto projects = register_module("projects", torch::nn::ModuleList());
  for (int k = 0; k < 4; ++k) {
    projects_.push_back(Conv2dLayer(options_.dim_in, oc[k], 1, 1, 0, true, to));
    projects->push_back(projects_.back());
  }
  auto resize = register_module("resize_layers", torch::nn::ModuleList());
  resize0_ = ConvTranspose2dLayer(oc[0], oc[0], 4, 4, to);
  resize1_ = ConvTranspose2dLayer(oc[1], oc[1], 2, 2, to);
  resize3_ = Conv2dLayer(oc[3], oc[3], 3, 2, 1, true, to);
  resize->push_back(resize0_);
  resize->push_back(resize1_);
  resize->push_back(torch::nn::Identity());
  resize->push_back(resize3_);
  scratch_ = register_module("scratch", DptSingleScratch(options_, to));
}

DptOutput DptHeadImpl::forward(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w) const {
  RRR_CHECK(feats.size() == 4) << "the DPT head takes four out-layer features, got " << feats.size();
  const int64_t p = options_.patch_size;
  RRR_CHECK(image_h % p == 0 && image_w % p == 0)
      << "image size " << image_h << "x" << image_w << " is not a multiple of the patch size " << p;
  const int64_t B = feats[0].size(0), S = feats[0].size(1);
  const int64_t hw = (image_h / p) * (image_w / p);
  std::vector<torch::Tensor> flat;
  for (const torch::Tensor& f : feats) {
    RRR_CHECK(f.dim() == 4 && f.size(0) == B && f.size(1) == S && f.size(2) == hw && f.size(3) == options_.dim_in)
        << "head feature of shape " << f.sizes() << ", expected (" << B << ", " << S << ", " << hw << ", "
        << options_.dim_in << ")";
    flat.push_back(f.reshape({B * S, hw, options_.dim_in}));
  }
  std::vector<torch::Tensor> depth, sky;
  for (int64_t n0 = 0; n0 < B * S; n0 += options_.frame_chunk) {
    const int64_t n1 = std::min<int64_t>(n0 + options_.frame_chunk, B * S);
    std::vector<torch::Tensor> part;
    for (const torch::Tensor& f : flat) part.push_back(f.slice(0, n0, n1));
    DptOutput chunk = ForwardFrames(part, image_h, image_w);
    depth.push_back(chunk.depth);
    sky.push_back(chunk.sky);
  }
  DptOutput out;
  out.depth = torch::cat(depth, 0).reshape({B, S, image_h, image_w});
  out.sky = torch::cat(sky, 0).reshape({B, S, image_h, image_w});
  return out;
}

DptOutput DptHeadImpl::ForwardFrames(const std::vector<torch::Tensor>& feats, int64_t image_h,
                                     int64_t image_w) const {
  const int64_t p = options_.patch_size;
  const int64_t ph = image_h / p, pw = image_w / p;
  const int64_t n = feats[0].size(0);
  const DptSingleScratchImpl& s = *scratch_;

  std::vector<torch::Tensor> rn(4);
  for (int k = 0; k < 4; ++k) {
    torch::Tensor x = feats[k].permute({0, 2, 1}).reshape({n, options_.dim_in, ph, pw});
    x = projects_[k]->forward(x);
    if (k == 0) x = resize0_->forward(x);
    if (k == 1) x = resize1_->forward(x);
    if (k == 3) x = resize3_->forward(x);
    rn[k] = s.layer_rn[k]->forward(x);
  }
  torch::Tensor fused = s.refinenet[3]->forward(rn[3], torch::Tensor(), rn[2].size(2), rn[2].size(3));
  fused = s.refinenet[2]->forward(fused, rn[2], rn[1].size(2), rn[1].size(3));
  fused = s.refinenet[1]->forward(fused, rn[1], rn[0].size(2), rn[0].size(3));
  fused = s.refinenet[0]->forward(fused, rn[0], 0, 0);

  torch::Tensor neck = ResizeBilinearAlignCorners(s.output_conv1->forward(fused), ph * p, pw * p);
  DptOutput out;
  out.depth = torch::exp(s.output_conv2->forward(neck).select(1, 0));
  out.sky = torch::relu(s.sky_output_conv2->forward(neck).select(1, 0));
  return out;
}

}  // namespace rrr
