// rrr/model/camera_decoder_relative: R^3's relative camera decoder (`cam_dec`, CameraDecRel).
//
// It is DA3's CameraDec (shared MLP z = backbone(cam_token), fc_t / fc_qvec / fc_fov; only the
// FoV is used by R^3: fc_fov = Linear + ReLU is the focal head) plus a pair head on
// [z_i ; z_j]: rel_backbone = Linear(2C, C), ReLU, Linear(C, C), ReLU, then fc_rel_t (-> 3, raw
// translation), fc_rel_qvec (-> 4, raw xyzw quaternion, not normalised), fc_rel_conf (-> 1,
// rotation confidence logit) and fc_rel_conf_t (-> 1, translation confidence logit);
// rel_conf = 0.5 (conf_t + conf_r) of the logits. The FoV of edge (i, j) is frame j's own.
// Edge i -> j maps camera-i to camera-j coordinates (w2c composition T_j = T_rel T_i; see
// pose_encoding.h). `fc_abs_fov` is in the checkpoints but never used by the official code,
// so it is built (to load) and never called.
// Module names follow the state dict relative to `cam_dec.`.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include "rrr/model/camera_decoder.h"
#include "rrr/model/head_layers.h"

namespace rrr {

// Confidences and poses of a batch of edges src -> dst; P edges per batch element.
struct RelativeEdges {
  torch::Tensor rel_t;   // (B, P, 3) raw translation
  torch::Tensor rel_q;   // (B, P, 4) raw quaternion xyzw
  torch::Tensor conf_r;  // (B, P) rotation confidence logit (fc_rel_conf)
  torch::Tensor conf_t;  // (B, P) translation confidence logit (fc_rel_conf_t)
  torch::Tensor conf;    // (B, P) 0.5 (conf_t + conf_r)
};

// Which ordered pairs (i, j) a whole-clip forward evaluates.
enum class RelativePairSet {
  kCausal,  // i < j (past -> current), the batch causal mode
  kAll,     // every i != j (full-context mode)
};

// Whole-clip outputs in the official (B, S, S, ...) layout, index [b, i, j] = edge i -> j; entries
// of pairs not evaluated are 0, except rel_fov whose diagonal holds each frame's own fov.
struct RelativeCameraOutput {
  torch::Tensor projected;     // (B, S, C) z
  torch::Tensor abs_pose_enc;  // (B, S, 9) absolute branch [t, q, fov_h, fov_w]
  torch::Tensor fov_hw;        // (B, S, 2)
  torch::Tensor rel_t;         // (B, S, S, 3)
  torch::Tensor rel_q;         // (B, S, S, 4)
  torch::Tensor rel_fov;       // (B, S, S, 2)
  torch::Tensor rel_conf_r;    // (B, S, S)
  torch::Tensor rel_conf_t;    // (B, S, S)
  torch::Tensor rel_conf;      // (B, S, S)
  torch::Tensor rel_mask;      // (B, S, S) bool: the pair was evaluated
};

// Streaming outputs: N current frames against M memory frames, edges memory m -> current n.
struct StreamingCameraOutput {
  torch::Tensor projected;     // (B, N, C) z of the current frames (to cache as memory)
  torch::Tensor abs_pose_enc;  // (B, N, 9)
  torch::Tensor fov_hw;        // (B, N, 2)
  torch::Tensor rel_t;         // (B, M, N, 3)
  torch::Tensor rel_q;         // (B, M, N, 4)
  torch::Tensor rel_fov;       // (B, M, N, 2) fov of the current frame n
  torch::Tensor rel_conf_r;    // (B, M, N)
  torch::Tensor rel_conf_t;    // (B, M, N)
  torch::Tensor rel_conf;      // (B, M, N)
};

class CameraDecoderRelativeImpl : public CameraDecoderImpl {
 public:
  explicit CameraDecoderRelativeImpl(const CameraDecoderOptions& options,
                                     const torch::TensorOptions& tensor_options = torch::TensorOptions());

  // cam_token: (B, S, C), the whole clip.
  RelativeCameraOutput forward(const torch::Tensor& cam_token, RelativePairSet pairs) const;

  // The streaming step: cam_token (B, N, C) of the current frame(s) against the memory frames'
  // cached projected tokens z (B, M, C) (M may be 0).
  StreamingCameraOutput ForwardAgainstMemory(const torch::Tensor& cam_token,
                                             const torch::Tensor& memory_projected) const;

  // The pair head on projected tokens: z_src, z_dst (B, P, C) -> P edges src -> dst.
  RelativeEdges PairHead(const torch::Tensor& z_src, const torch::Tensor& z_dst) const;

 private:
  ReluMlp2 rel_backbone_{nullptr};
  LinearLayer fc_rel_t_{nullptr}, fc_rel_qvec_{nullptr}, fc_rel_conf_{nullptr}, fc_rel_conf_t_{nullptr};
  LinearRelu fc_abs_fov_{nullptr};
};
TORCH_MODULE(CameraDecoderRelative);

}  // namespace rrr
