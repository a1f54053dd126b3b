// rrr/model/dpt_head: DA3 DPT (single output + sky), the official dpt.py forward step by step.
#include "rrr/model/dpt_head.h"

#include <torch/torch.h>

#include <string>

#include "rrr/core/error.h"

namespace rrr {

DptSingleScratchImpl::DptSingleScratchImpl(const DualDptOptions& o, const torch::TensorOptions& to) {
  const int64_t f = o.features;
  layer_rn = RegisterStageAdapters(*this, o.out_channels, f, to);
  refinenet = RegisterFusionChain(*this, "", f, to);
  output_conv1 = register_module("output_conv1", Conv2dLayer(f, f / 2, 3, 1, 1, true, to));
  output_conv2 = register_module("output_conv2", MainOutput(f, o.last_features, to, /*channels=*/1));
  sky_output_conv2 = register_module("sky_output_conv2", MainOutput(f, o.last_features, to, /*channels=*/1));
}

DptHeadImpl::DptHeadImpl(const DualDptOptions& options, const torch::TensorOptions& to) : options_(options) {
  options_.Check();
  stages_ = DptStageLayers(*this, options_.dim_in, options_.out_channels, to);
  scratch_ = register_module("scratch", DptSingleScratch(options_, to));
}

DptOutput DptHeadImpl::forward(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w) const {
  const int64_t B = feats.empty() ? 0 : feats[0].size(0), S = feats.empty() ? 0 : feats[0].size(1);
  std::vector<torch::Tensor> depth, sky;
  for (const auto& part :
       DptInputChunks(feats, image_h, image_w, options_.patch_size, options_.dim_in, options_.frame_chunk)) {
    DptOutput chunk = ForwardFrames(part, image_h, image_w);
    depth.push_back(chunk.depth);
    sky.push_back(chunk.sky);
  }
  DptOutput out;
  out.depth = torch::cat(depth, 0).reshape({B, S, image_h, image_w});
  out.sky = torch::cat(sky, 0).reshape({B, S, image_h, image_w});
  return out;
}

DptOutput DptHeadImpl::ForwardFrames(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w) const {
  const int64_t p = options_.patch_size;
  const int64_t ph = image_h / p, pw = image_w / p;
  const int64_t n = feats[0].size(0);
  const DptSingleScratchImpl& s = *scratch_;

  std::vector<torch::Tensor> rn(4);
  for (int k = 0; k < 4; ++k) {
    torch::Tensor x = feats[k].permute({0, 2, 1}).reshape({n, options_.dim_in, ph, pw});
    rn[k] = s.layer_rn[k]->forward(stages_.Resize(k, stages_.Project(k, x)));
  }
  const torch::Tensor fused = FuseRefineNetChain(s.refinenet, rn);

  torch::Tensor neck = ResizeBilinearAlignCorners(s.output_conv1->forward(fused), ph * p, pw * p);
  DptOutput out;
  out.depth = torch::exp(s.output_conv2->forward(neck).select(1, 0));
  out.sky = torch::relu(s.sky_output_conv2->forward(neck).select(1, 0));
  return out;
}

}  // namespace rrr
