// Tests of train/losses and train/pose_targets: hand-computed values on small cases, and
// analytic gradients against central finite differences in double precision.
#include <cmath>
#include <functional>
#include <limits>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"
#include "train/losses.h"
#include "train/pose_targets.h"

namespace rrr {
namespace {

double Softplus(double x) { return std::log1p(std::exp(x)); }
double Item(const torch::Tensor& t) { return t.item<double>(); }
const auto kDouble = torch::TensorOptions().dtype(torch::kDouble);

// Central finite differences of a scalar function of `inputs`, compared with autograd.
void ExpectGradientsMatch(std::vector<torch::Tensor> inputs,
                          const std::function<torch::Tensor(const std::vector<torch::Tensor>&)>& f,
                          double tolerance = 1e-6) {
  for (auto& t : inputs) t.requires_grad_(true);
  torch::Tensor value = f(inputs);
  value.backward();
  const double h = 1e-6;
  for (size_t k = 0; k < inputs.size(); ++k) {
    torch::Tensor analytic = inputs[k].grad().clone();
    torch::Tensor flat = inputs[k].detach().view(-1);  // shares storage with inputs[k]
    for (int64_t e = 0; e < flat.numel(); ++e) {
      const double original = flat[e].item<double>();
      double plus, minus;
      {
        torch::NoGradGuard no_grad;
        flat[e] = original + h;
        plus = Item(f(inputs));
        flat[e] = original - h;
        minus = Item(f(inputs));
        flat[e] = original;
      }
      const double numeric = (plus - minus) / (2 * h);
      const double got = analytic.view(-1)[e].item<double>();
      EXPECT_NEAR(got, numeric, tolerance * std::max(1.0, std::abs(numeric))) << "input " << k << " element " << e;
    }
  }
}

// Two-frame targets: identity relative pose on the edge 0 -> 1.
RelativePoseTargets IdentityTargets(int64_t frames) {
  RelativePoseTargets targets;
  targets.rel_t = torch::zeros({1, frames, frames, 3}, kDouble);
  targets.rel_q = torch::zeros({1, frames, frames, 4}, kDouble);
  targets.rel_q.index_put_({torch::indexing::Ellipsis, 3}, 1.0);
  targets.valid = torch::ones({1, frames, frames}, torch::kBool);
  return targets;
}

TEST(PairSetMask, CausalIsStrictUpperTriangleAndAllExcludesDiagonal) {
  const torch::Tensor causal = PairSetMask(3, SupervisedPairs::kCausal);
  const torch::Tensor all = PairSetMask(3, SupervisedPairs::kAll);
  EXPECT_EQ(causal.sum().item<int64_t>(), 3);
  EXPECT_EQ(all.sum().item<int64_t>(), 6);
  EXPECT_TRUE(causal[0][1].item<bool>());
  EXPECT_FALSE(causal[1][0].item<bool>());
  EXPECT_FALSE(all[2][2].item<bool>());
  EXPECT_TRUE(all[2][0].item<bool>());
}

TEST(RelativePoseLoss, HandComputedCausalPair) {
  const RelativePoseTargets targets = IdentityTargets(2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Edge 0 -> 1 carries the prediction; the reverse edge and the diagonal hold NaN, which the
  // causal pair set must never touch.
  torch::Tensor t = torch::full({1, 2, 2, 3}, nan, kDouble);
  torch::Tensor q = torch::full({1, 2, 2, 4}, nan, kDouble);
  torch::Tensor cr = torch::full({1, 2, 2}, nan, kDouble);
  torch::Tensor ct = torch::full({1, 2, 2}, nan, kDouble);
  t[0][0][1] = torch::tensor({0.1, 0.2, -0.3}, kDouble);
  q[0][0][1] = torch::tensor({0.0, 0.0, -1.8, -2.4}, kDouble);  // -3 * (0, 0, 0.6, 0.8): sign and norm
  cr[0][0][1] = 1.0;
  ct[0][0][1] = -0.5;
  const RelativePoseLoss loss = ComputeRelativePoseLoss(t, q, cr, ct, targets, SupervisedPairs::kCausal);
  const double c_r = Softplus(1.0), c_t = Softplus(-0.5);
  // l_rot = |(0,0,0.6,0.8) - (0,0,0,1)|_1 = 0.8; l_trans = 0.6.
  EXPECT_NEAR(Item(loss.rot), c_r * 0.8 - 0.2 * std::log(c_r), 1e-12);
  EXPECT_NEAR(Item(loss.trans), c_t * 0.6 - 0.2 * std::log(c_t), 1e-12);
  EXPECT_NEAR(Item(loss.total), Item(loss.rot) + Item(loss.trans), 1e-12);
  EXPECT_NEAR(Item(loss.rot_l1), 0.8, 1e-12);
  EXPECT_NEAR(Item(loss.trans_l1), 0.6, 1e-12);
  EXPECT_EQ(loss.num_pairs, 1);
}

TEST(RelativePoseLoss, AllPairsAveragesBothDirectionsAndSkipsInvalid) {
  RelativePoseTargets targets = IdentityTargets(3);
  targets.valid[0][2].fill_(false);  // frame 2 has no pose: edges 2 -> x excluded
  targets.valid.index_put_({0, torch::indexing::Slice(), 2}, false);
  torch::Tensor t = torch::zeros({1, 3, 3, 3}, kDouble);
  torch::Tensor q = torch::zeros({1, 3, 3, 4}, kDouble);
  q.index_put_({torch::indexing::Ellipsis, 3}, 1.0);
  t[0][0][1][0] = 0.5;   // edge 0 -> 1: l_trans 0.5
  t[0][1][0][2] = -1.5;  // edge 1 -> 0: l_trans 1.5
  t[0][0][2][0] = 100;   // edge to the pose-less frame: excluded
  const torch::Tensor zero_logits = torch::zeros({1, 3, 3}, kDouble);
  const RelativePoseLoss loss = ComputeRelativePoseLoss(t, q, zero_logits, zero_logits, targets, SupervisedPairs::kAll);
  const double c = std::log(2.0);
  EXPECT_EQ(loss.num_pairs, 2);
  EXPECT_NEAR(Item(loss.trans), c * 1.0 - 0.2 * std::log(c), 1e-12);  // mean l_trans = 1.0
  EXPECT_NEAR(Item(loss.rot), -0.2 * std::log(c), 1e-12);
}

TEST(RelativePoseLoss, NoSupervisedPairIsAnError) {
  RelativePoseTargets targets = IdentityTargets(2);
  targets.valid.fill_(false);
  const torch::Tensor z3 = torch::zeros({1, 2, 2, 3}, kDouble), z4 = torch::zeros({1, 2, 2, 4}, kDouble);
  const torch::Tensor z = torch::zeros({1, 2, 2}, kDouble);
  EXPECT_THROW(ComputeRelativePoseLoss(z3, z4, z, z, targets, SupervisedPairs::kCausal), Error);
}

TEST(RelativePoseLoss, GradientsMatchFiniteDifferences) {
  torch::manual_seed(3);
  RelativePoseTargets targets;
  targets.rel_t = torch::randn({2, 3, 3, 3}, kDouble);
  targets.rel_q = torch::nn::functional::normalize(torch::randn({2, 3, 3, 4}, kDouble),
                                                   torch::nn::functional::NormalizeFuncOptions().dim(-1));
  targets.valid = torch::ones({2, 3, 3}, torch::kBool);
  ExpectGradientsMatch({torch::randn({2, 3, 3, 3}, kDouble), torch::randn({2, 3, 3, 4}, kDouble),
                        torch::randn({2, 3, 3}, kDouble), torch::randn({2, 3, 3}, kDouble)},
                       [&](const std::vector<torch::Tensor>& x) {
                         return ComputeRelativePoseLoss(x[0], x[1], x[2], x[3], targets, SupervisedPairs::kAll).total;
                       });
}

TEST(FocalLoss, HandComputedMeanOverValidFrames) {
  const torch::Tensor pred = torch::tensor({{{1.0, 1.2}, {0.5, 0.5}, {9.0, 9.0}}}, kDouble);
  const torch::Tensor target = torch::tensor({{{1.1, 1.0}, {0.5, 0.8}, {0.0, 0.0}}}, kDouble);
  const torch::Tensor valid = torch::tensor({{true, true, false}});
  EXPECT_NEAR(Item(ComputeFocalLoss(pred, target, valid)), (0.1 + 0.2 + 0.0 + 0.3) / 4, 1e-12);
}

TEST(DepthLoss, HandComputedMedianNormalisedWithMask) {
  // Frame 0: pixel 3 masked out. Medians over [1, 2, 4] and [2, 4, 6] are 2 and 4, so the
  // normalised maps are [0.5, 1, 2] and [0.5, 1, 1.5]: residuals [0, 0, 0.5].
  const torch::Tensor pred = torch::tensor({1.0, 2.0, 4.0, 8.0}, kDouble).reshape({1, 1, 1, 4});
  const torch::Tensor target = torch::tensor({2.0, 4.0, 6.0, 1000.0}, kDouble).reshape({1, 1, 1, 4});
  const torch::Tensor conf = torch::tensor({1.0, 2.0, 3.0, 9.0}, kDouble).reshape({1, 1, 1, 4});
  const torch::Tensor mask = torch::tensor({true, true, true, false}).reshape({1, 1, 1, 4});
  const DepthLoss loss = ComputeDepthLoss(pred, conf, target, mask);
  EXPECT_EQ(loss.num_pixels, 3);
  EXPECT_NEAR(Item(loss.total), (3.0 * 0.5 - 0.2 * (std::log(1.0) + std::log(2.0) + std::log(3.0))) / 3, 1e-12);
  EXPECT_NEAR(Item(loss.l1), 0.5 / 3, 1e-12);
}

TEST(DepthLoss, ScaleOfEitherSideDoesNotMatterAndEmptyFramesAreSkipped) {
  torch::manual_seed(5);
  const torch::Tensor target = torch::rand({1, 2, 3, 3}, kDouble) + 0.5;
  const torch::Tensor pred = target * torch::tensor({7.0, 0.1}, kDouble).reshape({1, 2, 1, 1});
  torch::Tensor mask = torch::ones({1, 2, 3, 3}, torch::kBool);
  mask[0][1].fill_(false);  // second frame has no valid pixel
  const torch::Tensor conf = torch::ones({1, 2, 3, 3}, kDouble);
  const DepthLoss loss = ComputeDepthLoss(pred, conf, target, mask);
  EXPECT_EQ(loss.num_pixels, 9);
  EXPECT_NEAR(Item(loss.l1), 0.0, 1e-12);
  EXPECT_NEAR(Item(loss.total), 0.0, 1e-12);  // conf 1: log term 0
}

TEST(DepthLoss, SceneUnitComparesPredictionWithTargetOverTheClipScale) {
  // Two clips of one frame, scales 2 and 4: targets [2, 4, 6] / 2 = [1, 2, 3] against the
  // prediction [1, 2, 4] (residual 1 on the last pixel; the masked 4th pixel never counts) and
  // [8, 8] / 4 = [2, 2] against [2, 3] (residual 1).
  const torch::Tensor pred = torch::tensor({1.0, 2.0, 4.0, 8.0, 2.0, 3.0, 0.0, 0.0}, kDouble).reshape({2, 1, 1, 4});
  const torch::Tensor target =
      torch::tensor({2.0, 4.0, 6.0, 1000.0, 8.0, 8.0, 1.0, 1.0}, kDouble).reshape({2, 1, 1, 4});
  const torch::Tensor conf = torch::ones({2, 1, 1, 4}, kDouble);
  const torch::Tensor mask =
      torch::tensor({true, true, true, false, true, true, false, false}).reshape({2, 1, 1, 4});
  const DepthLoss loss = ComputeDepthLoss(pred, conf, target, mask, 0.2, {2.0, 4.0});
  EXPECT_EQ(loss.num_pixels, 5);
  EXPECT_NEAR(Item(loss.l1), 2.0 / 5, 1e-12);
  EXPECT_NEAR(Item(loss.total), 2.0 / 5, 1e-12);  // conf 1: log term 0
  // Unlike the median-normalised loss, a prediction at the wrong scale now costs: twice the
  // correct maps give residuals equal to the targets.
  const torch::Tensor right = target / torch::tensor({2.0, 4.0}, kDouble).reshape({2, 1, 1, 1});
  EXPECT_NEAR(Item(ComputeDepthLoss(right, conf, target, mask, 0.2, {2.0, 4.0}).l1), 0.0, 1e-12);
  EXPECT_NEAR(Item(ComputeDepthLoss(2 * right, conf, target, mask, 0.2, {2.0, 4.0}).l1), (1 + 2 + 3 + 2 + 2) / 5.0,
              1e-12);
  EXPECT_NEAR(Item(ComputeDepthLoss(2 * right, conf, target, mask).l1), 0.0, 1e-12);
  EXPECT_THROW(ComputeDepthLoss(pred, conf, target, mask, 0.2, {2.0}), Error);
  EXPECT_THROW(ComputeDepthLoss(pred, conf, target, mask, 0.2, {2.0, 0.0}), Error);
  ExpectGradientsMatch({pred.clone() + 0.05, conf.clone() + 0.5}, [&](const std::vector<torch::Tensor>& x) {
    return ComputeDepthLoss(x[0], x[1], target, mask, 0.2, {2.0, 4.0}).total;
  });
}

TEST(DepthLoss, GradientsMatchFiniteDifferences) {
  torch::manual_seed(7);
  const torch::Tensor target = torch::rand({1, 2, 2, 3}, kDouble) + 0.5;
  torch::Tensor mask = torch::rand({1, 2, 2, 3}) > 0.2;
  mask[0][0][0][0] = true;
  mask[0][1][0][0] = true;
  ExpectGradientsMatch(
      {torch::rand({1, 2, 2, 3}, kDouble) + 0.5, torch::rand({1, 2, 2, 3}, kDouble) + 1.0},
      [&](const std::vector<torch::Tensor>& x) { return ComputeDepthLoss(x[0], x[1], target, mask).total; });
}

TEST(AbsolutePoseLoss, HandComputedAndGradients) {
  torch::Tensor pred = torch::zeros({1, 2, 9}, kDouble);
  torch::Tensor target = torch::zeros({1, 2, 9}, kDouble);
  target.index_put_({torch::indexing::Ellipsis, 6}, 1.0);
  pred.index_put_({torch::indexing::Ellipsis, 6}, -2.0);  // -q: zero rotation residual
  pred[0][1][0] = 0.3;
  pred[0][1][7] = 0.2;
  const AbsolutePoseLoss loss = ComputeAbsolutePoseLoss(pred, target, torch::ones({1, 2}, torch::kBool));
  EXPECT_NEAR(Item(loss.trans), 0.15, 1e-12);
  EXPECT_NEAR(Item(loss.rot), 0.0, 1e-12);
  EXPECT_NEAR(Item(loss.fov), 0.05, 1e-12);
  torch::manual_seed(11);
  const torch::Tensor random_target = torch::randn({2, 3, 9}, kDouble);
  ExpectGradientsMatch({torch::randn({2, 3, 9}, kDouble)}, [&](const std::vector<torch::Tensor>& x) {
    return ComputeAbsolutePoseLoss(x[0], random_target, torch::ones({2, 3}, torch::kBool)).total;
  });
}

ClipCameras TwoCameraClip() {
  ClipCameras clip;
  const Eigen::Matrix3d rz90 = MatrixFromAxisAngle(Eigen::Vector3d(0, 0, M_PI / 2));
  clip.world_from_cam = {Rigid3::Identity(), Rigid3(Eigen::Quaterniond(rz90), Eigen::Vector3d(1, 0, 0))};
  clip.has_pose = {true, true};
  PinholeIntrinsics k;
  k.fx = 100;
  k.fy = 50;
  clip.intrinsics = {k, k};
  clip.image_height = 100;
  clip.image_width = 200;
  return clip;
}

TEST(PoseTargets, RelativeEdgeIsTargetFromSourceScaled) {
  const RelativePoseTargets targets = MakeRelativePoseTargets({TwoCameraClip()}, {2.0}, torch::kDouble);
  // w2c_1 * c2w_0 = inverse of camera 1's pose: rotation Rz(-90 deg), translation -R^T t = (0, 1, 0).
  const double s = std::sqrt(0.5);
  EXPECT_TRUE(torch::allclose(targets.rel_t[0][0][1], torch::tensor({0.0, 0.5, 0.0}, kDouble), 0, 1e-12));
  const torch::Tensor q = targets.rel_q[0][0][1];
  const torch::Tensor expected = torch::tensor({0.0, 0.0, -s, s}, kDouble);
  EXPECT_TRUE(torch::allclose(q, expected, 0, 1e-12) || torch::allclose(q, -expected, 0, 1e-12)) << q;
  EXPECT_TRUE(torch::allclose(targets.rel_t[0][1][0], torch::tensor({0.5, 0.0, 0.0}, kDouble), 0, 1e-12));
  EXPECT_TRUE(targets.valid.all().item<bool>());
  const torch::Tensor abs = MakeAbsolutePoseTargets({TwoCameraClip()}, {2.0}, torch::kDouble);
  // Stage-1 targets are c2w in camera 0's frame, w2c_0 * c2w_1: the edge 1 -> 0.
  EXPECT_TRUE(torch::allclose(abs[0][1].slice(0, 0, 3), targets.rel_t[0][1][0], 0, 1e-12));
  // fov_h = 2 atan(50 / 50) = 90 deg, fov_w = 2 atan(100 / 100) = 90 deg.
  EXPECT_NEAR(abs[0][0][7].item<double>(), M_PI / 2, 1e-12);
  EXPECT_NEAR(abs[0][0][8].item<double>(), M_PI / 2, 1e-12);
}

TEST(PoseTargets, SceneScaleIsMeanOfPerFrameMediansWithCameraFallback) {
  torch::Tensor depth = torch::tensor({1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0}, kDouble).reshape({1, 2, 2, 2});
  torch::Tensor mask = depth < 50;
  depth = torch::cat({depth, torch::zeros_like(depth)});
  mask = torch::cat({mask, torch::zeros_like(mask)});
  ClipCameras spread = TwoCameraClip();
  spread.world_from_cam[1] = Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2, 0, 0));
  const std::vector<double> scales = SceneScales(depth, mask, {TwoCameraClip(), spread});
  EXPECT_NEAR(scales[0], (2.0 + 6.0) / 2, 1e-12);  // lower medians of [1 2 3 4] and [5 6 7]
  EXPECT_NEAR(scales[1], 1.0, 1e-12);              // centres (0,0,0), (2,0,0): mean distance 1
  // First-frame source: frame 0's lower median; when frame 0 has no valid pixel, frame 1's.
  const std::vector<double> first = SceneScales(depth, mask, {TwoCameraClip(), spread}, SceneScaleSource::kFirstFrame);
  EXPECT_NEAR(first[0], 2.0, 1e-12);
  EXPECT_NEAR(first[1], 1.0, 1e-12);
  torch::Tensor late_mask = mask.clone();
  late_mask[0][0].fill_(false);
  EXPECT_NEAR(SceneScales(depth, late_mask, {TwoCameraClip(), spread}, SceneScaleSource::kFirstFrame)[0], 6.0, 1e-12);
}

}  // namespace
}  // namespace rrr
