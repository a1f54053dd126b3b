// rrr/model/camera_decoder_relative: R^3 CameraDecRel (separate_rel_pose_confidence = true).
#include "rrr/model/camera_decoder_relative.h"

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

CameraDecoderRelativeImpl::CameraDecoderRelativeImpl(const CameraDecoderOptions& options,
                                                     const torch::TensorOptions& to)
    : CameraDecoderImpl(options, to) {
  const int64_t c = options_.dim_in;
  rel_backbone_ = register_module("rel_backbone", ReluMlp2(2 * c, c, to));
  fc_rel_t_ = register_module("fc_rel_t", LinearLayer(c, 3, to));
  fc_rel_qvec_ = register_module("fc_rel_qvec", LinearLayer(c, 4, to));
  fc_rel_conf_ = register_module("fc_rel_conf", LinearLayer(c, 1, to));
  fc_rel_conf_t_ = register_module("fc_rel_conf_t", LinearLayer(c, 1, to));
  fc_abs_fov_ = register_module("fc_abs_fov", LinearRelu(c, 2, to));
}

RelativeEdges CameraDecoderRelativeImpl::PairHead(const torch::Tensor& z_src, const torch::Tensor& z_dst) const {
  RRR_CHECK(z_src.dim() == 3 && z_src.sizes() == z_dst.sizes() && z_src.size(2) == options_.dim_in)
      << "pair head inputs of shapes " << z_src.sizes() << " and " << z_dst.sizes();
  const int64_t B = z_src.size(0), P = z_src.size(1);
  RelativeEdges e;
  if (P == 0) {
    const auto opt = z_src.options();
    e.rel_t = torch::zeros({B, 0, 3}, opt);
    e.rel_q = torch::zeros({B, 0, 4}, opt);
    e.conf_r = e.conf_t = e.conf = torch::zeros({B, 0}, opt);
    return e;
  }
  const torch::Tensor pair = torch::cat({z_src, z_dst}, -1).reshape({B * P, -1});
  const torch::Tensor feat = rel_backbone_->forward(pair);
  e.rel_t = fc_rel_t_->forward(feat).reshape({B, P, 3});
  e.rel_q = fc_rel_qvec_->forward(feat).reshape({B, P, 4});
  e.conf_t = fc_rel_conf_t_->forward(feat).reshape({B, P});
  e.conf_r = fc_rel_conf_->forward(feat).reshape({B, P});
  e.conf = 0.5 * (e.conf_t + e.conf_r);
  return e;
}

RelativeCameraOutput CameraDecoderRelativeImpl::forward(const torch::Tensor& cam_token, RelativePairSet pairs) const {
  RelativeCameraOutput out;
  out.projected = Project(cam_token);
  out.abs_pose_enc = PoseEncodingFromProjected(out.projected);
  out.fov_hw = out.abs_pose_enc.slice(-1, 7, 9);
  const int64_t B = cam_token.size(0), S = cam_token.size(1);
  const auto opt = out.projected.options();

  torch::Tensor mask = pairs == RelativePairSet::kCausal ? torch::triu(torch::ones({S, S}, opt.dtype(torch::kBool)), 1)
                                                         : torch::logical_not(torch::eye(S, opt.dtype(torch::kBool)));
  const torch::Tensor idx = mask.nonzero();  // (P, 2), row-major order like torch.nonzero
  const torch::Tensor i_idx = idx.select(1, 0), j_idx = idx.select(1, 1);

  out.rel_t = torch::zeros({B, S, S, 3}, opt);
  out.rel_q = torch::zeros({B, S, S, 4}, opt);
  out.rel_conf = torch::zeros({B, S, S}, opt);
  out.rel_conf_t = torch::zeros({B, S, S}, opt);
  out.rel_conf_r = torch::zeros({B, S, S}, opt);
  out.rel_fov = torch::zeros({B, S, S, 2}, opt);
  const torch::Tensor diag = torch::arange(S, opt.dtype(torch::kLong));
  using torch::indexing::Slice;
  out.rel_fov.index_put_({Slice(), diag, diag}, out.fov_hw);
  if (idx.size(0) > 0) {
    const RelativeEdges e = PairHead(out.projected.index_select(1, i_idx), out.projected.index_select(1, j_idx));
    out.rel_t.index_put_({Slice(), i_idx, j_idx}, e.rel_t);
    out.rel_q.index_put_({Slice(), i_idx, j_idx}, e.rel_q);
    out.rel_conf.index_put_({Slice(), i_idx, j_idx}, e.conf);
    out.rel_conf_t.index_put_({Slice(), i_idx, j_idx}, e.conf_t);
    out.rel_conf_r.index_put_({Slice(), i_idx, j_idx}, e.conf_r);
    out.rel_fov.index_put_({Slice(), i_idx, j_idx}, out.fov_hw.index_select(1, j_idx));
  }
  out.rel_mask = mask.unsqueeze(0).expand({B, S, S});
  return out;
}

StreamingCameraOutput CameraDecoderRelativeImpl::ForwardAgainstMemory(const torch::Tensor& cam_token,
                                                                      const torch::Tensor& memory_projected) const {
  StreamingCameraOutput out;
  out.projected = Project(cam_token);
  out.abs_pose_enc = PoseEncodingFromProjected(out.projected);
  out.fov_hw = out.abs_pose_enc.slice(-1, 7, 9);
  const int64_t B = cam_token.size(0), N = cam_token.size(1);
  RRR_CHECK(memory_projected.dim() == 3 && memory_projected.size(0) == B && memory_projected.size(2) == options_.dim_in)
      << "memory tokens of shape " << memory_projected.sizes();
  const int64_t M = memory_projected.size(1);
  // Pairs in (m, n) order: m-major, as the official memory path lays them out.
  const int64_t C = options_.dim_in;
  const torch::Tensor z_src = memory_projected.unsqueeze(2).expand({B, M, N, C}).reshape({B, M * N, C});
  const torch::Tensor z_dst = out.projected.unsqueeze(1).expand({B, M, N, C}).reshape({B, M * N, C});
  const RelativeEdges e = PairHead(z_src, z_dst);
  out.rel_t = e.rel_t.reshape({B, M, N, 3});
  out.rel_q = e.rel_q.reshape({B, M, N, 4});
  out.rel_conf_r = e.conf_r.reshape({B, M, N});
  out.rel_conf_t = e.conf_t.reshape({B, M, N});
  out.rel_conf = e.conf.reshape({B, M, N});
  out.rel_fov = out.fov_hw.unsqueeze(1).expand({B, M, N, 2}).contiguous();
  return out;
}

}  // namespace rrr
