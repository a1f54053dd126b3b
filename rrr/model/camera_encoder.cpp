// rrr/model/camera_encoder: poses -> camera tokens.
#include "rrr/model/camera_encoder.h"

#include <torch/torch.h>

#include "rrr/core/error.h"
#include "rrr/model/pose_encoding.h"

namespace rrr {
namespace {
constexpr double kEncoderNormEps = 1e-5;  // nn.LayerNorm default, used throughout CameraEnc
constexpr int64_t kEncoderMlpRatio = 4;   // CameraEnc's mlp_ratio
}  // namespace

CameraEncoderImpl::CameraEncoderImpl(const CameraEncoderOptions& o, int64_t embed_dim, const torch::TensorOptions& to) {
  pose_branch = register_module("pose_branch", Mlp(9, o.hidden, embed_dim, to));
  token_norm = register_module("token_norm", LayerNormLayer(embed_dim, kEncoderNormEps, to));
  auto list = register_module("trunk", torch::nn::ModuleList());
  for (int i = 0; i < o.depth; ++i) {
    BlockOptions bo;
    bo.dim = embed_dim;
    bo.num_heads = o.num_heads;
    bo.mlp_hidden = kEncoderMlpRatio * embed_dim;
    bo.qk_norm = false;
    bo.norm_eps = kEncoderNormEps;
    trunk.push_back(Block(bo, to));
    list->push_back(trunk.back());
  }
  trunk_norm = register_module("trunk_norm", LayerNormLayer(embed_dim, kEncoderNormEps, to));
}

torch::Tensor CameraEncoderImpl::forward(const torch::Tensor& cam_from_world, const torch::Tensor& intrinsics,
                                         int64_t image_h, int64_t image_w) const {
  RRR_CHECK(cam_from_world.dim() == 4 && intrinsics.dim() == 4) << "poses must be (B, S, 4, 4) and (B, S, 3, 3)";
  const torch::Tensor world_from_cam = InvertRigid(cam_from_world);
  const torch::Tensor encoding = CamerasToPoseEncoding(world_from_cam, intrinsics, image_h, image_w);
  torch::Tensor tokens = token_norm->forward(pose_branch->forward(encoding));
  for (const auto& block : trunk) tokens = block->forward(tokens);
  return trunk_norm->forward(tokens);
}

}  // namespace rrr
