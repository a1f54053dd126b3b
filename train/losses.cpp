// train/losses: see losses.h. Every loss first selects the supervised elements with boolean
// indexing, so unsupervised entries (zeros, or anything else) never reach a log or a division.
#include "train/losses.h"

#include <cmath>

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {
namespace {

using torch::indexing::Slice;

// q / |q| along the last dimension (the head's quaternion is not normalised).
torch::Tensor NormalizeQuaternion(const torch::Tensor& q) {
  return q / q.norm(2, -1, /*keepdim=*/true).clamp_min(1e-8);
}

// min(|a - b|_1, |a + b|_1) along the last dimension: q and -q are the same rotation.
torch::Tensor SignInvariantL1(const torch::Tensor& a, const torch::Tensor& b) {
  return torch::min((a - b).abs().sum(-1), (a + b).abs().sum(-1));
}

void CheckShape(const torch::Tensor& t, std::vector<int64_t> shape, const char* name) {
  RRR_CHECK(t.defined()) << name << " is undefined";
  RRR_CHECK(t.sizes() == c10::IntArrayRef(shape))
      << name << " has shape " << t.sizes() << ", expected " << c10::IntArrayRef(shape);
}

}  // namespace

torch::Tensor PairSetMask(int64_t num_frames, SupervisedPairs pairs, const torch::TensorOptions& options) {
  const auto bool_options = options.dtype(torch::kBool);
  torch::Tensor ones = torch::ones({num_frames, num_frames}, bool_options);
  if (pairs == SupervisedPairs::kCausal) return torch::triu(ones, /*diagonal=*/1);
  return ones.logical_and(torch::eye(num_frames, bool_options).logical_not());
}

RelativePoseLoss ComputeRelativePoseLoss(const torch::Tensor& pred_t, const torch::Tensor& pred_q,
                                         const torch::Tensor& conf_r_logit, const torch::Tensor& conf_t_logit,
                                         const RelativePoseTargets& targets, SupervisedPairs pairs, double alpha) {
  RRR_CHECK(pred_t.dim() == 4) << "pred_t must be (B,S,S,3), got " << pred_t.sizes();
  const int64_t batch = pred_t.size(0), frames = pred_t.size(1);
  CheckShape(pred_t, {batch, frames, frames, 3}, "pred_t");
  CheckShape(pred_q, {batch, frames, frames, 4}, "pred_q");
  CheckShape(conf_r_logit, {batch, frames, frames}, "conf_r_logit");
  CheckShape(conf_t_logit, {batch, frames, frames}, "conf_t_logit");
  CheckShape(targets.rel_t, {batch, frames, frames, 3}, "targets.rel_t");
  CheckShape(targets.rel_q, {batch, frames, frames, 4}, "targets.rel_q");
  CheckShape(targets.valid, {batch, frames, frames}, "targets.valid");

  const torch::Tensor supervised =
      targets.valid.to(pred_t.device(), torch::kBool)
          .logical_and(PairSetMask(frames, pairs, torch::TensorOptions().device(pred_t.device())).unsqueeze(0));
  const int64_t num_pairs = supervised.sum().item<int64_t>();
  RRR_CHECK(num_pairs > 0) << "no supervised pair in the batch (every clip lacks ground-truth poses)";

  const torch::Tensor t_hat = pred_t.index({supervised});                       // (P, 3)
  const torch::Tensor q_hat = NormalizeQuaternion(pred_q.index({supervised}));  // (P, 4)
  const torch::Tensor t_star = targets.rel_t.to(pred_t.options()).index({supervised});
  const torch::Tensor q_star = targets.rel_q.to(pred_t.options()).index({supervised});
  const torch::Tensor c_r = torch::softplus(conf_r_logit.index({supervised}));
  const torch::Tensor c_t = torch::softplus(conf_t_logit.index({supervised}));

  const torch::Tensor l_rot = SignInvariantL1(q_hat, q_star);
  const torch::Tensor l_trans = (t_hat - t_star).abs().sum(-1);

  RelativePoseLoss loss;
  loss.rot = (c_r * l_rot - alpha * torch::log(c_r)).mean();
  loss.trans = (c_t * l_trans - alpha * torch::log(c_t)).mean();
  loss.total = loss.rot + loss.trans;
  loss.rot_l1 = l_rot.mean();
  loss.trans_l1 = l_trans.mean();
  loss.num_pairs = num_pairs;
  return loss;
}

torch::Tensor ComputeFocalLoss(const torch::Tensor& pred_fov, const torch::Tensor& target_fov,
                               const torch::Tensor& valid) {
  RRR_CHECK(pred_fov.dim() == 3 && pred_fov.size(2) == 2) << "pred_fov must be (B,S,2), got " << pred_fov.sizes();
  CheckShape(target_fov, pred_fov.sizes().vec(), "target_fov");
  CheckShape(valid, {pred_fov.size(0), pred_fov.size(1)}, "valid");
  const torch::Tensor selected = valid.to(pred_fov.device(), torch::kBool);
  RRR_CHECK(selected.any().item<bool>()) << "no frame with a ground-truth focal length";
  return (pred_fov.index({selected}) - target_fov.to(pred_fov.options()).index({selected})).abs().mean();
}

torch::Tensor MaskedMedian(const torch::Tensor& values, const torch::Tensor& mask) {
  RRR_CHECK(values.sizes() == mask.sizes()) << "values " << values.sizes() << " vs mask " << mask.sizes();
  const int64_t n = values.size(0);
  const torch::Tensor flat_values = values.reshape({n, -1});
  const torch::Tensor flat_mask = mask.reshape({n, -1}).to(torch::kBool);
  std::vector<torch::Tensor> medians;
  medians.reserve(n);
  for (int64_t i = 0; i < n; ++i) {
    const torch::Tensor selected = flat_values[i].masked_select(flat_mask[i]);
    medians.push_back(selected.numel() > 0
                          ? selected.median()
                          : torch::full({}, std::numeric_limits<double>::quiet_NaN(), values.options()));
  }
  return torch::stack(medians);
}

DepthLoss ComputeDepthLoss(const torch::Tensor& pred_depth, const torch::Tensor& pred_conf, const torch::Tensor& target,
                           const torch::Tensor& mask, double alpha, const std::vector<double>& scene_scale) {
  RRR_CHECK(pred_depth.dim() == 4) << "pred_depth must be (B,S,H,W), got " << pred_depth.sizes();
  const bool in_scene_unit = !scene_scale.empty();
  RRR_CHECK(!in_scene_unit || static_cast<int64_t>(scene_scale.size()) == pred_depth.size(0))
      << "one scene scale per clip: " << scene_scale.size() << " for " << pred_depth.size(0) << " clips";
  for (const double s : scene_scale) RRR_CHECK(s > 0.0 && std::isfinite(s)) << "scene scale must be positive, got " << s;
  CheckShape(pred_conf, pred_depth.sizes().vec(), "pred_conf");
  CheckShape(target, pred_depth.sizes().vec(), "target");
  CheckShape(mask, pred_depth.sizes().vec(), "mask");
  const int64_t frames = pred_depth.size(0) * pred_depth.size(1);
  const torch::Tensor d = pred_depth.reshape({frames, -1});
  const torch::Tensor c = pred_conf.reshape({frames, -1});
  const torch::Tensor t = target.to(pred_depth.options()).reshape({frames, -1});
  const torch::Tensor m = mask.to(pred_depth.device(), torch::kBool).reshape({frames, -1});

  std::vector<torch::Tensor> weighted, plain;
  int64_t num_pixels = 0;
  for (int64_t f = 0; f < frames; ++f) {
    const torch::Tensor d_f = d[f].masked_select(m[f]);
    if (d_f.numel() == 0) continue;
    const torch::Tensor t_f = t[f].masked_select(m[f]);
    const torch::Tensor c_f = c[f].masked_select(m[f]);
    // Medians are clamped away from 0 so a degenerate frame cannot divide by zero.
    const torch::Tensor residual =
        in_scene_unit ? (d_f - t_f / scene_scale[f / pred_depth.size(1)]).abs()
                      : (d_f / d_f.median().clamp_min(1e-8) - t_f / t_f.median().clamp_min(1e-8)).abs();
    weighted.push_back((c_f * residual - alpha * torch::log(c_f)).sum());
    plain.push_back(residual.sum());
    num_pixels += d_f.numel();
  }
  RRR_CHECK(num_pixels > 0) << "no valid depth pixel in the batch";
  DepthLoss loss;
  loss.total = torch::stack(weighted).sum() / static_cast<double>(num_pixels);
  loss.l1 = torch::stack(plain).sum() / static_cast<double>(num_pixels);
  loss.num_pixels = num_pixels;
  return loss;
}

AbsolutePoseLoss ComputeAbsolutePoseLoss(const torch::Tensor& pred_pose_enc, const torch::Tensor& target_pose_enc,
                                         const torch::Tensor& valid) {
  RRR_CHECK(pred_pose_enc.dim() == 3 && pred_pose_enc.size(2) == 9)
      << "pred_pose_enc must be (B,S,9), got " << pred_pose_enc.sizes();
  CheckShape(target_pose_enc, pred_pose_enc.sizes().vec(), "target_pose_enc");
  CheckShape(valid, {pred_pose_enc.size(0), pred_pose_enc.size(1)}, "valid");
  const torch::Tensor selected = valid.to(pred_pose_enc.device(), torch::kBool);
  RRR_CHECK(selected.any().item<bool>()) << "no frame with a ground-truth pose";
  const torch::Tensor pred = pred_pose_enc.index({selected});
  const torch::Tensor target = target_pose_enc.to(pred_pose_enc.options()).index({selected});
  AbsolutePoseLoss loss;
  loss.trans = (pred.index({Slice(), Slice(0, 3)}) - target.index({Slice(), Slice(0, 3)})).abs().sum(-1).mean();
  loss.rot =
      SignInvariantL1(NormalizeQuaternion(pred.index({Slice(), Slice(3, 7)})), target.index({Slice(), Slice(3, 7)}))
          .mean();
  loss.fov = (pred.index({Slice(), Slice(7, 9)}) - target.index({Slice(), Slice(7, 9)})).abs().mean();
  loss.total = loss.trans + loss.rot + loss.fov;
  return loss;
}

}  // namespace rrr
