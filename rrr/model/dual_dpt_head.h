// rrr/model/dual_dpt_head: DA3's DualDPT dense head (depth + confidence, optional ray branch).
//
// Input: the four out-layer patch features (B, S, h*w, dim_in), h = H/patch, w = W/patch, in
// out-layer order. Per frame: LayerNorm(dim_in) -> 1x1 projections to out_channels[k] -> UV
// pos-embed -> resize (ConvT x4, ConvT x2, identity, 3x3 stride-2 conv) -> layer{k}_rn 3x3 convs
// to `features` -> two independent RefineNet chains (main, aux) up to 8h x 8w.
// Main: output_conv1 (features -> features/2), bilinear to H x W, pos-embed, output_conv2
// (3x3 -> last_features, ReLU, 1x1 -> 2): depth = exp(ch0), depth_conf = exp(ch1) + 1.
// Aux (ray): output_conv1_aux[3] (five plain 3x3 convs), pos-embed, output_conv2_aux[3]
// (3x3, LayerNorm over channels, ReLU, 1x1 -> 7): ray = ch0..5 (linear, at 8h x 8w, not
// upsampled), ray_conf = exp(ch6) + 1. Only the last of the four aux levels is ever used; the
// other three exist so that the state dict matches the checkpoints, and are never computed.
// The LayerNorm inside output_conv2_aux.{0..3} is one shared module (tied in the checkpoints).
//
// Module names follow the official state dict relative to `head.` (norm, projects.K,
// resize_layers.K, scratch.layerK_rn, scratch.refinenetK[_aux].*, scratch.output_conv1,
// scratch.output_conv2.{0,2}, scratch.output_conv1_aux.L.{0..4}, scratch.output_conv2_aux.L.{0,2,5}).
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <vector>

#include "rrr/core/options.h"
#include "rrr/model/dpt_fusion.h"
#include "rrr/model/head_layers.h"

namespace rrr {

struct DualDptOptions {
  int features = 256;                                   // fusion width (DA3-Large 256, DA3-Small 64)
  std::vector<int> out_channels{256, 512, 1024, 1024};  // the four projection widths
  int last_features = 32;                               // width before the final 1x1 conv (32 everywhere)
  bool ray_branch = true;                               // the aux (ray) branch exists in the weights
  // Set by the network from the backbone, not read from the head section of a config:
  int dim_in = 2048;       // 2 * embed_dim (the [local | global] out-layer features)
  int patch_size = 14;     // image pixels per patch
  double norm_eps = 1e-5;  // head.norm LayerNorm eps (nn.LayerNorm default)
  int frame_chunk = 8;     // frames per pass through the head (bounds peak memory; no numeric effect)

  // Declares the config keys features, out_channels, last_features, ray_branch.
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Outputs; ray / ray_conf are undefined when the ray branch was not computed.
struct DualDptOutput {
  torch::Tensor depth;       // (B, S, H, W)
  torch::Tensor depth_conf;  // (B, S, H, W)
  torch::Tensor ray;         // (B, S, 8h, 8w, 6): direction xyz, origin xyz
  torch::Tensor ray_conf;    // (B, S, 8h, 8w)
};

// output_conv1_aux.L: five 3x3 convs features -> f/2 -> f -> f/2 -> f -> f/2, no activations.
class AuxNeckImpl : public torch::nn::Module {
 public:
  AuxNeckImpl(int64_t features, const torch::TensorOptions& options);
  torch::Tensor forward(torch::Tensor x) const;
  std::vector<Conv2dLayer> convs;
};
TORCH_MODULE(AuxNeck);

// output_conv2_aux.L: 0 = 3x3 conv f/2 -> last, 2 = LayerNorm(last) over channels (shared),
// 4 = ReLU, 5 = 1x1 conv last -> 7 (indices 1 and 3 are the permutes around the LayerNorm).
class AuxOutputImpl : public torch::nn::Module {
 public:
  AuxOutputImpl(int64_t features, int64_t last_features, LayerNormLayer shared_norm,
                const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;
  Conv2dLayer conv0{nullptr}, conv5{nullptr};
  LayerNormLayer norm{nullptr};
};
TORCH_MODULE(AuxOutput);

// output_conv2: 0 = 3x3 conv f/2 -> last, 1 = ReLU, 2 = 1x1 conv last -> channels (2 for DualDPT's
// depth + confidence; 1 for the DPT head's depth and sky outputs).
class MainOutputImpl : public torch::nn::Module {
 public:
  MainOutputImpl(int64_t features, int64_t last_features, const torch::TensorOptions& options, int64_t channels = 2);
  torch::Tensor forward(const torch::Tensor& x) const;
  Conv2dLayer conv0{nullptr}, conv2{nullptr};
};
TORCH_MODULE(MainOutput);

// The `scratch` submodule: stage adapters, both fusion chains and the output convs.
class DptScratchImpl : public torch::nn::Module {
 public:
  DptScratchImpl(const DualDptOptions& options, const torch::TensorOptions& tensor_options);

  std::vector<Conv2dLayer> layer_rn;          // layer1_rn .. layer4_rn
  std::vector<FeatureFusionBlock> refinenet;  // refinenet1 .. refinenet4
  std::vector<FeatureFusionBlock> refinenet_aux;
  Conv2dLayer output_conv1{nullptr};
  MainOutput output_conv2{nullptr};
  std::vector<AuxNeck> output_conv1_aux;
  std::vector<AuxOutput> output_conv2_aux;
  LayerNormLayer aux_norm{nullptr};  // the one LayerNorm of all output_conv2_aux levels
};
TORCH_MODULE(DptScratch);

class DualDptHeadImpl : public torch::nn::Module {
 public:
  explicit DualDptHeadImpl(const DualDptOptions& options,
                           const torch::TensorOptions& tensor_options = torch::TensorOptions());

  // feats: the four (B, S, h*w, dim_in) out-layer features; image_h x image_w: the input image
  // size (multiples of the patch size). compute_ray: run the aux branch (needs ray_branch).
  DualDptOutput forward(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w,
                        bool compute_ray) const;

  const DualDptOptions& options() const { return options_; }
  // Frames per pass (no numeric effect; the memory estimate probes with 1 to separate the per-pass
  // transients from what every frame keeps). Error when not positive.
  void set_frame_chunk(int frames);

 private:
  // One chunk of frames: feats are (N, h*w, dim_in).
  DualDptOutput ForwardFrames(const std::vector<torch::Tensor>& feats, int64_t image_h, int64_t image_w,
                              bool compute_ray) const;

  DualDptOptions options_;
  LayerNormLayer norm_{nullptr};
  DptStageLayers stages_;
  DptScratch scratch_{nullptr};
};
TORCH_MODULE(DualDptHead);

}  // namespace rrr
