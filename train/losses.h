// train/losses: the R^3 training objective (paper §3.4 and its appendix on pose supervision).
//
// All losses are LibTorch expressions, differentiable in the predictions, in any floating dtype
// (float32 in training, float64 in the gradient tests). Conventions (docs/training.md):
//  * an edge i -> j is T_rel = w2c_j * c2w_i (maps camera-i to camera-j coordinates), stored at
//    index [b, i, j]; quaternions are xyzw (Hamilton, scalar last);
//  * translations are in units of the clip's scene scale s = mean over frames of the per-frame
//    median of valid ground-truth depth -- the same per-frame medians that normalise the depth
//    loss, so depth and translation are supervised in one unit (see pose_targets.h);
//  * confidences are c = softplus(logit) and enter as c * l1 - alpha * log c, alpha = 0.2.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/types.h>

#include "train/train_modes.h"

namespace rrr {

// The -alpha log c regulariser weight of the paper (alpha = 0.2).
constexpr double kConfidenceAlpha = 0.2;

// (S, S) bool mask of the pairs in `pairs` for a clip of S frames (index [i, j] = edge i -> j).
torch::Tensor PairSetMask(int64_t num_frames, SupervisedPairs pairs,
                          const torch::TensorOptions& options = torch::TensorOptions());

// Ground-truth relative poses of every ordered pair of a batch of clips (see pose_targets.h).
struct RelativePoseTargets {
  torch::Tensor rel_t;  // (B, S, S, 3) translation of w2c_j * c2w_i, divided by the scene scale
  torch::Tensor rel_q;  // (B, S, S, 4) unit xyzw quaternion of its rotation
  torch::Tensor valid;  // (B, S, S) bool: both frames have a ground-truth pose
};

struct RelativePoseLoss {
  torch::Tensor total;     // scalar: mean over pairs of L_rot + L_trans
  torch::Tensor rot;       // scalar: mean of c_R l_rot - alpha log c_R
  torch::Tensor trans;     // scalar: mean of c_T l_trans - alpha log c_T
  torch::Tensor rot_l1;    // scalar, no gradient use intended: mean raw rotation residual
  torch::Tensor trans_l1;  // scalar: mean raw translation residual
  int64_t num_pairs = 0;
};

// Confidence-weighted relative-pose loss over the supervised pairs (pair set & targets.valid).
// pred_t (B,S,S,3), pred_q (B,S,S,4) raw xyzw (normalised here, as the official code does before
// use), conf_r_logit / conf_t_logit (B,S,S). Residuals:
//   l_rot   = min(|q_hat - q*|_1, |q_hat + q*|_1) with q_hat = q / |q| (q and -q are one rotation),
//   l_trans = |t_hat - t*|_1.
// Throws rrr::Error when no pair is supervised (a batch that cannot produce a gradient).
RelativePoseLoss ComputeRelativePoseLoss(const torch::Tensor& pred_t, const torch::Tensor& pred_q,
                                         const torch::Tensor& conf_r_logit, const torch::Tensor& conf_t_logit,
                                         const RelativePoseTargets& targets, SupervisedPairs pairs,
                                         double alpha = kConfidenceAlpha);

// Plain L1 focal-length term: mean over valid frames and both components of |fov_hat - fov*|,
// on the head's [fov_h, fov_w] in radians (R^3's focal head predicts field-of-view angles).
// pred_fov, target_fov (B,S,2); valid (B,S) bool.
torch::Tensor ComputeFocalLoss(const torch::Tensor& pred_fov, const torch::Tensor& target_fov,
                               const torch::Tensor& valid);

struct DepthLoss {
  torch::Tensor total;  // scalar: (1/|M|) sum_p (Sigma_p |D~ - D*~| - alpha log Sigma_p)
  torch::Tensor l1;     // scalar: (1/|M|) sum_p |D~ - D*~|
  int64_t num_pixels = 0;
};

// Depth loss in per-frame median-normalised space: each frame's prediction and target are divided
// by their own median over the frame's valid pixels (the lower median for an even count, as
// torch::median). pred_depth, pred_conf (> 0, DualDPT's exp + 1), target (B,S,H,W); mask (B,S,H,W)
// bool. Frames without valid pixels contribute nothing; throws rrr::Error when no pixel is valid.
// With `scene_scale` (B values > 0, train/pose_targets.h) the loss is instead |D - D* / s_b|: the
// target in the unit of the clip's translation targets, the prediction not normalised, so the
// network's depth and translations share one unit (loss.depth_normalization: scene_scale).
DepthLoss ComputeDepthLoss(const torch::Tensor& pred_depth, const torch::Tensor& pred_conf, const torch::Tensor& target,
                           const torch::Tensor& mask, double alpha = kConfidenceAlpha,
                           const std::vector<double>& scene_scale = {});

struct AbsolutePoseLoss {
  torch::Tensor total;  // scalar: trans + rot + fov
  torch::Tensor trans;  // mean |t_hat - t*|_1 over valid frames
  torch::Tensor rot;    // mean sign-invariant |q_hat - q*|_1
  torch::Tensor fov;    // mean |fov_hat - fov*| (both components)
};

// Stage-1 absolute-pose loss of the frame-causal camera decoder: pred_pose_enc (B,S,9) = [t, q xyzw
// raw, fov_h, fov_w] of c2w in the frame of the clip's first camera (frame 0 is the origin),
// target_pose_enc the same built by MakeAbsolutePoseTargets (translation / scene scale); valid
// (B,S) bool. Plain L1 (the absolute branch has no confidence).
AbsolutePoseLoss ComputeAbsolutePoseLoss(const torch::Tensor& pred_pose_enc, const torch::Tensor& target_pose_enc,
                                         const torch::Tensor& valid);

// Median over the true entries of `mask` in each leading slice: values, mask (N, ...) -> (N) medians
// (lower median); entries without any valid value are NaN. Differentiable in `values`.
torch::Tensor MaskedMedian(const torch::Tensor& values, const torch::Tensor& mask);

}  // namespace rrr
