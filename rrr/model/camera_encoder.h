// rrr/model/camera_encoder: DA3's pose-conditioning camera encoder (`cam_enc`, CameraEnc).
//
// Given world-to-camera extrinsics (B, S, 4, 4) and pixel intrinsics (B, S, 3, 3): invert to
// camera-to-world, encode as [t, quat xyzw, fov_h, fov_w] (fov = 2 atan((H/2) / fy), ...), then
// pose_branch (Mlp 9 -> hidden -> C, exact GELU), token_norm, `depth` trunk Blocks attending
// across the S frames (no QK-norm, no RoPE, LayerNorm eps 1e-5, MLP ratio 4), trunk_norm.
// The (B, S, C) result replaces the camera token at block alt_start.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <vector>

#include "rrr/model/model_config.h"
#include "rrr/model/transformer_block.h"

namespace rrr {

class CameraEncoderImpl : public torch::nn::Module {
 public:
  CameraEncoderImpl(const CameraEncoderOptions& options, int64_t embed_dim, const torch::TensorOptions& tensor_options);

  // cam_from_world (B, S, 4, 4) (or (B, S, 3, 4)), intrinsics (B, S, 3, 3) -> (B, S, C).
  torch::Tensor forward(const torch::Tensor& cam_from_world, const torch::Tensor& intrinsics, int64_t image_h,
                        int64_t image_w) const;

  Mlp pose_branch{nullptr};
  LayerNormLayer token_norm{nullptr}, trunk_norm{nullptr};
  std::vector<Block> trunk;
};
TORCH_MODULE(CameraEncoder);

}  // namespace rrr
