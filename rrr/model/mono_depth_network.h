// rrr/model/mono_depth_network: DA3's single-frame depth network, the architecture of the
// DA3-Metric (DA3METRIC-LARGE) and DA3-Mono checkpoints (model config family da3_mono).
//
// DepthAnything3Net with a DINOv2 backbone whose blocks all attend within a frame (alt_start -1,
// no camera token, no QK-norm, no RoPE, cat_token off: out-layer features are norm(x)), a DPT
// head with a sky head (rrr/model/dpt_head.h) and no camera decoder. The forward ends with the
// official "mono sky" step: pixels with sky >= 0.3 get the 0.99 quantile (linear interpolation)
// of the depth of every non-sky pixel in the call, when both sets have more than 10 pixels. The
// official code takes that quantile from 100000 pixels drawn at random when there are more;
// rrr takes it from all of them (deterministic; equal below 100000 pixels).
//
// DA3-Metric's depth is canonical: metres for a camera with a 300-pixel focal length. The DA3
// code makes it metric by depth * f / 300 with f the mean of fx and fy in pixels of the network
// input (CanonicalToMetricDepth); the official R^3 code uses the raw output as metres.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <string>
#include <vector>

#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/dino_backbone.h"
#include "rrr/model/dpt_head.h"
#include "rrr/model/model_config.h"

namespace rrr {

struct MonoDepthOutput {
  torch::Tensor depth;       // (B, S, H, W) after the sky step
  torch::Tensor depth_head;  // (B, S, H, W) the DPT head's depth before it
  torch::Tensor sky;         // (B, S, H, W)
  torch::Tensor sky_depth;   // scalar: the depth given to sky pixels; undefined when not applied
  BackboneOutput backbone;
};

// The official mono sky step on (B, S, H, W) maps; returns the new depth and sets *fill to the value
// given to sky pixels (undefined when the step did not apply).
torch::Tensor FillSkyWithFarDepth(const torch::Tensor& depth, const torch::Tensor& sky, torch::Tensor* fill);

// depth * mean(fx, fy) / canonical_focal; focal_px broadcasts against depth's leading dims
// ((B, S) or a scalar), in pixels of the network input.
torch::Tensor CanonicalToMetricDepth(const torch::Tensor& depth, const torch::Tensor& focal_px,
                                     double canonical_focal = 300.0);

class MonoDepthNetworkImpl : public torch::nn::Module {
 public:
  // config.family must be da3_mono.
  explicit MonoDepthNetworkImpl(const ModelConfig& config, const torch::TensorOptions& tensor_options = {});

  // images (B, S, 3, H, W), ImageNet-normalised, H and W multiples of the patch size. Frames are
  // independent except for the sky step's shared quantile (as in the official forward).
  MonoDepthOutput forward(const torch::Tensor& images) const;

  const ModelConfig& config() const { return config_; }

 private:
  ModelConfig config_;
  Backbone backbone_{nullptr};
  DptHead head_{nullptr};
};
TORCH_MODULE(MonoDepthNetwork);

// Fills every parameter from a DA3-Metric / DA3-Mono safetensors file (prefix `model.` as
// released, or bare); missing keys and shape mismatches are one InputError naming them.
CheckpointLoadReport LoadCheckpoint(MonoDepthNetwork& network, const std::string& path);

// The DA3METRIC-LARGE architecture (configs/model/da3_metric_large.yaml), for a checkpoint without
// rrr metadata: the config file when given, else the checkpoint's `rrr_model_config`, else this.
ModelConfig ResolveMonoModelConfig(const std::string& checkpoint, const std::string& model_config);

}  // namespace rrr
