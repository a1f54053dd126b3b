// rrr/model/da3_network: DepthAnything3Net as DA3 and R^3 build it -- backbone, DualDPT head,
// camera decoder (absolute for DA3, relative for R^3), optional camera encoder (DA3 pose
// conditioning) -- with the forward outputs as one struct.
//
// State-dict names are the official DepthAnything3Net ones without the file prefix:
// backbone.pretrained.*, head.*, cam_dec.*, cam_enc.* (see checkpoint_loader.h for prefixes).
// Parameters are allocated uninitialised on the given device (weights come from a checkpoint).
//
// Attention modes: full (DA3, R^3 full-context) or frame-causal (R^3 training / streaming);
// with a FrameKVCache the call is a streaming step: the new frame(s) attend to the cached
// context and are appended to it (see kv_cache.h). The R^3 pair head of a whole-clip call
// evaluates the chosen pair set; a streaming step's edges against memory frames are computed
// by the caller with relative_decoder()->ForwardAgainstMemory on cached projected tokens.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <vector>

#include "rrr/model/camera_decoder.h"
#include "rrr/model/camera_decoder_relative.h"
#include "rrr/model/camera_encoder.h"
#include "rrr/model/dino_backbone.h"
#include "rrr/model/dual_dpt_head.h"
#include "rrr/model/model_config.h"

namespace rrr {

struct NetworkForwardOptions {
  GlobalAttentionMode attention = GlobalAttentionMode::kFull;
  bool compute_depth = true;   // run the DualDPT head at all (false: pose-only forwards)
  bool compute_ray = true;     // run DualDPT's ray branch (only when the weights hold it)
  bool compute_camera = true;  // run the camera decoder
  // DA3 pose conditioning: (B, S, 4, 4) w2c and (B, S, 3, 3) pixel intrinsics, or undefined.
  torch::Tensor cond_extrinsics, cond_intrinsics;
  // R^3 whole-clip pair set (ignored in streaming steps and for DA3).
  RelativePairSet pairs = RelativePairSet::kCausal;
  // Backbone streaming controls (cache, frame ids, reference frame); see BackboneForwardOptions.
  int64_t reference_frame = 0;
  FrameKVCache* cache = nullptr;
  std::vector<int64_t> frame_ids;
  bool commit_to_cache = true;
  // Training: recompute each backbone block in the backward pass (BackboneForwardOptions).
  bool checkpoint_blocks = false;
};

struct NetworkOutput {
  // DualDPT
  torch::Tensor depth, depth_conf;  // (B, S, H, W)
  torch::Tensor ray, ray_conf;      // (B, S, 8h, 8w, 6), (B, S, 8h, 8w); undefined if skipped
  // Backbone
  BackboneOutput backbone;
  torch::Tensor cam_enc_tokens;  // (B, S, C) when conditioned
  // DA3 absolute decoder
  torch::Tensor pose_enc;    // (B, S, 9) c2w [t, q xyzw, fov_h, fov_w]
  torch::Tensor extrinsics;  // (B, S, 3, 4) w2c
  torch::Tensor intrinsics;  // (B, S, 3, 3)
  // R^3 relative decoder (whole clip)
  RelativeCameraOutput relative;
};

class Da3NetworkImpl : public torch::nn::Module {
 public:
  explicit Da3NetworkImpl(const ModelConfig& config, const torch::TensorOptions& tensor_options = {});

  // images (B, S, 3, H, W), ImageNet-normalised.
  NetworkOutput forward(const torch::Tensor& images, const NetworkForwardOptions& options) const;

  const ModelConfig& config() const { return config_; }
  Backbone backbone() const { return backbone_; }
  DualDptHead head() const { return head_; }
  CameraDecoder absolute_decoder() const { return cam_dec_abs_; }          // null for R^3
  CameraDecoderRelative relative_decoder() const { return cam_dec_rel_; }  // null for DA3
  CameraEncoder camera_encoder() const { return cam_enc_; }                // null if absent

 private:
  ModelConfig config_;
  Backbone backbone_{nullptr};
  DualDptHead head_{nullptr};
  CameraDecoder cam_dec_abs_{nullptr};
  CameraDecoderRelative cam_dec_rel_{nullptr};
  CameraEncoder cam_enc_{nullptr};
};
TORCH_MODULE(Da3Network);

}  // namespace rrr
