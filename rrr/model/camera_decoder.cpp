// rrr/model/camera_decoder: DA3 CameraDec.
#include "rrr/model/camera_decoder.h"

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

void CameraDecoderOptions::Visit(OptionVisitor& v) { v.Field("dim_in", dim_in, "camera-token width (2 * embed_dim)"); }

void CameraDecoderOptions::Check() const {
  RequireOption(dim_in > 0, "camera.dim_in", "must be positive", "2 * embed_dim");
}

ReluMlp2Impl::ReluMlp2Impl(int64_t in_features, int64_t out_features, const torch::TensorOptions& options) {
  fc0 = register_module("0", LinearLayer(in_features, out_features, options));
  fc2 = register_module("2", LinearLayer(out_features, out_features, options));
}

torch::Tensor ReluMlp2Impl::forward(const torch::Tensor& x) const {
  return fc2->forward(fc0->forward(x).relu_()).relu_();
}

LinearReluImpl::LinearReluImpl(int64_t in_features, int64_t out_features, const torch::TensorOptions& options) {
  fc0 = register_module("0", LinearLayer(in_features, out_features, options));
}

torch::Tensor LinearReluImpl::forward(const torch::Tensor& x) const { return fc0->forward(x).relu_(); }

CameraDecoderImpl::CameraDecoderImpl(const CameraDecoderOptions& options, const torch::TensorOptions& to)
    : options_(options) {
  options_.Check();
  const int64_t c = options_.dim_in;
  backbone_ = register_module("backbone", ReluMlp2(c, c, to));
  fc_t_ = register_module("fc_t", LinearLayer(c, 3, to));
  fc_qvec_ = register_module("fc_qvec", LinearLayer(c, 4, to));
  fc_fov_ = register_module("fc_fov", LinearRelu(c, 2, to));
}

torch::Tensor CameraDecoderImpl::Project(const torch::Tensor& cam_token) const {
  RRR_CHECK(cam_token.dim() == 3 && cam_token.size(2) == options_.dim_in)
      << "camera token of shape " << cam_token.sizes() << ", expected (B, S, " << options_.dim_in << ")";
  const int64_t B = cam_token.size(0), S = cam_token.size(1);
  return backbone_->forward(cam_token.reshape({B * S, -1})).reshape({B, S, -1});
}

torch::Tensor CameraDecoderImpl::PoseEncodingFromProjected(const torch::Tensor& z) const {
  const int64_t B = z.size(0), S = z.size(1);
  const torch::Tensor flat = z.reshape({B * S, -1});
  return torch::cat({fc_t_->forward(flat).reshape({B, S, 3}), fc_qvec_->forward(flat).reshape({B, S, 4}),
                     fc_fov_->forward(flat).reshape({B, S, 2})},
                    -1);
}

CameraDecoderOutput CameraDecoderImpl::forward(const torch::Tensor& cam_token) const {
  CameraDecoderOutput out;
  out.projected = Project(cam_token);
  out.pose_enc = PoseEncodingFromProjected(out.projected);
  return out;
}

}  // namespace rrr
