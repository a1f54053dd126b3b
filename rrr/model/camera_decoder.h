// rrr/model/camera_decoder: DA3's absolute camera decoder (`cam_dec`, CameraDec).
//
// z = backbone(cam_token) with backbone = Linear(C, C), ReLU, Linear(C, C), ReLU (C = dim_in =
// 2 * embed_dim, the [local | global] camera token of the last out layer, not normalised); then
// fc_t (-> 3), fc_qvec (-> 4, xyzw) and fc_fov = Linear(-> 2) + ReLU (fov_h, fov_w radians).
// pose_enc = [t, q, fov_h, fov_w] is camera-to-world; DecodeCameraPoseEncoding
// (pose_encoding.h) turns it into DA3's w2c `extrinsics` and pixel `intrinsics`.
// Module names follow the state dict relative to `cam_dec.`: backbone.{0,2}, fc_t, fc_qvec, fc_fov.0.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include "rrr/core/options.h"
#include "rrr/model/head_layers.h"

namespace rrr {

struct CameraDecoderOptions {
  int dim_in = 2048;  // 2 * embed_dim; set by the network from the backbone
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Linear(in, out), ReLU, Linear(out, out), ReLU as an nn.Sequential with children "0" and "2".
class ReluMlp2Impl : public torch::nn::Module {
 public:
  ReluMlp2Impl(int64_t in_features, int64_t out_features, const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;
  LinearLayer fc0{nullptr}, fc2{nullptr};
};
TORCH_MODULE(ReluMlp2);

// Linear + ReLU as an nn.Sequential with child "0" (fc_fov, fc_abs_fov).
class LinearReluImpl : public torch::nn::Module {
 public:
  LinearReluImpl(int64_t in_features, int64_t out_features, const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;
  LinearLayer fc0{nullptr};
};
TORCH_MODULE(LinearRelu);

struct CameraDecoderOutput {
  torch::Tensor projected;  // (B, S, C) z = backbone(cam_token)
  torch::Tensor pose_enc;   // (B, S, 9) [t, q xyzw, fov_h, fov_w]
};

class CameraDecoderImpl : public torch::nn::Module {
 public:
  explicit CameraDecoderImpl(const CameraDecoderOptions& options,
                             const torch::TensorOptions& tensor_options = torch::TensorOptions());

  // cam_token: (B, S, C).
  CameraDecoderOutput forward(const torch::Tensor& cam_token) const;
  // The absolute outputs from already projected tokens z (B, S, C).
  torch::Tensor PoseEncodingFromProjected(const torch::Tensor& projected) const;
  // z = backbone(cam_token), (B, S, C).
  torch::Tensor Project(const torch::Tensor& cam_token) const;

  const CameraDecoderOptions& options() const { return options_; }

 protected:
  CameraDecoderOptions options_;
  ReluMlp2 backbone_{nullptr};
  LinearLayer fc_t_{nullptr}, fc_qvec_{nullptr};
  LinearRelu fc_fov_{nullptr};
};
TORCH_MODULE(CameraDecoder);

}  // namespace rrr
