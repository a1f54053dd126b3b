// rrr/model/dual_dpt_head: DA3 DualDPT, the official dualdpt.py forward step by step.
#include "rrr/model/dual_dpt_head.h"

#include <torch/torch.h>

#include <string>

#include "rrr/core/error.h"
#include "rrr/model/uv_position_embedding.h"

namespace rrr {

void DualDptOptions::Visit(OptionVisitor& v) {
  v.Field("features", features, "fusion width of the RefineNet chains");
  v.Field("out_channels", out_channels, "widths of the four 1x1 projections");
  v.Field("last_features", last_features, "width before the final 1x1 output conv");
  v.Field("ray_branch", ray_branch, "the aux (ray) branch exists in the weights");
}

void DualDptOptions::Check() const {
  RequireOption(features > 0 && features % 8 == 0, "head.features", "must be a positive multiple of 8", "e.g. 256");
  RequireOption(out_channels.size() == 4, "head.out_channels", "must list four widths", "[256, 512, 1024, 1024]");
  for (int c : out_channels) {
    RequireOption(c > 0 && c % 4 == 0, "head.out_channels", "every width must be a positive multiple of 4",
                  "e.g. [256, 512, 1024, 1024]");
  }
  RequireOption(last_features > 0, "head.last_features", "must be positive", "32");
  RequireOption(dim_in > 0, "head.dim_in", "must be positive", "2 * embed_dim");
  RequireOption(patch_size > 0, "head.patch_size", "must be positive", "14");
  RequireOption(norm_eps > 0, "head.norm_eps", "must be positive", "1e-5");
  RequireOption(frame_chunk > 0, "head.frame_chunk", "must be positive", "8");
}

AuxNeckImpl::AuxNeckImpl(int64_t f, const torch::TensorOptions& options) {
  const int64_t widths[6] = {f, f / 2, f, f / 2, f, f / 2};
  for (int i = 0; i < 5; ++i) {
    convs.push_back(register_module(std::to_string(i), Conv2dLayer(widths[i], widths[i + 1], 3, 1, 1, true, options)));
  }
}

torch::Tensor AuxNeckImpl::forward(torch::Tensor x) const {
  for (const Conv2dLayer& conv : convs) x = conv->forward(x);
  return x;
}

AuxOutputImpl::AuxOutputImpl(int64_t f, int64_t last, LayerNormLayer shared_norm, const torch::TensorOptions& options) {
  conv0 = register_module("0", Conv2dLayer(f / 2, last, 3, 1, 1, true, options));
  norm = register_module("2", std::move(shared_norm));
  conv5 = register_module("5", Conv2dLayer(last, 7, 1, 1, 0, true, options));
}

torch::Tensor AuxOutputImpl::forward(const torch::Tensor& x) const {
  torch::Tensor y = conv0->forward(x);
  y = norm->forward(y.permute({0, 2, 3, 1})).permute({0, 3, 1, 2});
  return conv5->forward(torch::relu(y));
}

MainOutputImpl::MainOutputImpl(int64_t f, int64_t last, const torch::TensorOptions& options, int64_t channels) {
  conv0 = register_module("0", Conv2dLayer(f / 2, last, 3, 1, 1, true, options));
  conv2 = register_module("2", Conv2dLayer(last, channels, 1, 1, 0, true, options));
}

torch::Tensor MainOutputImpl::forward(const torch::Tensor& x) const {
  return conv2->forward(conv0->forward(x).relu_());
}

DptScratchImpl::DptScratchImpl(const DualDptOptions& o, const torch::TensorOptions& to) {
  const int64_t f = o.features;
  layer_rn = RegisterStageAdapters(*this, o.out_channels, f, to);
  refinenet = RegisterFusionChain(*this, "", f, to);
  output_conv1 = register_module("output_conv1", Conv2dLayer(f, f / 2, 3, 1, 1, true, to));
  output_conv2 = register_module("output_conv2", MainOutput(f, o.last_features, to));
  if (o.ray_branch) {
    refinenet_aux = RegisterFusionChain(*this, "_aux", f, to);
    auto necks = register_module("output_conv1_aux", torch::nn::ModuleList());
    auto outputs = register_module("output_conv2_aux", torch::nn::ModuleList());
    aux_norm = LayerNormLayer(o.last_features, 1e-5, to);
    for (int level = 0; level < 4; ++level) {
      output_conv1_aux.push_back(AuxNeck(f, to));
      necks->push_back(output_conv1_aux.back());
      output_conv2_aux.push_back(AuxOutput(f, o.last_features, aux_norm, to));
      outputs->push_back(output_conv2_aux.back());
    }
  }
}

DualDptHeadImpl::DualDptHeadImpl(const DualDptOptions& options, const torch::TensorOptions& to) : options_(options) {
  options_.Check();
  norm_ = register_module("norm", LayerNormLayer(options_.dim_in, options_.norm_eps, to));
  stages_ = DptStageLayers(*this, options_.dim_in, options_.out_channels, to);
  scratch_ = register_module("scratch", DptScratch(options_, to));
}

void DualDptHeadImpl::set_frame_chunk(int frames) {
  RRR_CHECK(frames > 0) << "frame chunk " << frames;
  options_.frame_chunk = frames;
}

DualDptOutput DualDptHeadImpl::forward(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w,
                                       bool compute_ray) const {
  RRR_CHECK(!compute_ray || options_.ray_branch) << "the ray branch was not built (head.ray_branch false)";
  const int64_t B = feats.empty() ? 0 : feats[0].size(0), S = feats.empty() ? 0 : feats[0].size(1);
  std::vector<DualDptOutput> chunks;
  for (const auto& part :
       DptInputChunks(feats, image_h, image_w, options_.patch_size, options_.dim_in, options_.frame_chunk)) {
    chunks.push_back(ForwardFrames(part, image_h, image_w, compute_ray));
  }
  auto gather = [&](torch::Tensor DualDptOutput::*field) -> torch::Tensor {
    if (!(chunks[0].*field).defined()) return torch::Tensor();
    std::vector<torch::Tensor> parts;
    for (const DualDptOutput& c : chunks) parts.push_back(c.*field);
    torch::Tensor all = parts.size() == 1 ? parts[0] : torch::cat(parts, 0);
    std::vector<int64_t> shape{B, S};
    for (int64_t d = 1; d < all.dim(); ++d) shape.push_back(all.size(d));
    return all.reshape(shape);
  };
  DualDptOutput out;
  out.depth = gather(&DualDptOutput::depth);
  out.depth_conf = gather(&DualDptOutput::depth_conf);
  out.ray = gather(&DualDptOutput::ray);
  out.ray_conf = gather(&DualDptOutput::ray_conf);
  return out;
}

DualDptOutput DualDptHeadImpl::ForwardFrames(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w,
                                             bool compute_ray) const {
  const int64_t p = options_.patch_size;
  const int64_t ph = image_h / p, pw = image_w / p;
  const int64_t n = feats[0].size(0);
  const DptScratchImpl& s = *scratch_;

  // 1) Per stage: norm -> (N, C, ph, pw) -> 1x1 projection -> UV pos-embed -> resize -> layerK_rn.
  std::vector<torch::Tensor> rn(4);
  for (int k = 0; k < 4; ++k) {
    torch::Tensor x = norm_->forward(feats[k]);
    x = x.permute({0, 2, 1}).reshape({n, options_.dim_in, ph, pw});
    x = stages_.Resize(k, AddUvPositionEmbedding(stages_.Project(k, x), image_w, image_h));
    rn[k] = s.layer_rn[k]->forward(x);
  }

  // 2) The two independent fusion chains, coarse to fine; refinenet1 doubles to 8ph x 8pw.
  DualDptOutput result;
  {
    torch::Tensor main = s.output_conv1->forward(FuseRefineNetChain(s.refinenet, rn));
    main = ResizeBilinearAlignCorners(main, ph * p, pw * p);
    main = AddUvPositionEmbedding(main, image_w, image_h);
    const torch::Tensor logits = s.output_conv2->forward(main);  // (N, 2, H, W)
    result.depth = torch::exp(logits.select(1, 0));
    result.depth_conf = torch::exp(logits.select(1, 1)) + 1;
  }
  if (compute_ray) {
    // Only the last aux level is used; levels 0..2 would be computed and discarded upstream.
    torch::Tensor aux = s.output_conv1_aux[3]->forward(FuseRefineNetChain(s.refinenet_aux, rn));
    aux = AddUvPositionEmbedding(aux, image_w, image_h);
    const torch::Tensor logits = s.output_conv2_aux[3]->forward(aux).permute({0, 2, 3, 1});  // (N, 8h, 8w, 7)
    result.ray = logits.slice(3, 0, 6).contiguous();
    result.ray_conf = torch::exp(logits.select(3, 6)) + 1;
  }
  return result;
}

}  // namespace rrr
