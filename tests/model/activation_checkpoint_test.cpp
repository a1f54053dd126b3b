// tests/model/activation_checkpoint_test: block-level gradient checkpointing
// (rrr/model/activation_checkpoint.h) changes memory, not results: the r3_tiny_a parity network's
// outputs and every parameter gradient are the same with and without it, under fp32 and under
// bf16 autocast; and a checkpointed call keeps only its input for the backward pass.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <string>

#include "rrr/model/activation_checkpoint.h"
#include "rrr/model/autocast.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"

namespace rrr {
namespace {

std::string ParityCase(const std::string& rel) { return std::string(RRR_TEST_DATA_DIR) + "/parity/" + rel; }

// A scalar from every training output of a causal whole-clip forward, and the gradients.
std::pair<torch::Tensor, std::vector<torch::Tensor>> LossAndGradients(Da3Network& net, const torch::Tensor& images,
                                                                      bool checkpoint) {
  for (auto& p : net->parameters()) p.mutable_grad() = torch::Tensor();
  NetworkForwardOptions fo;
  fo.attention = GlobalAttentionMode::kCausal;
  fo.compute_ray = false;
  fo.checkpoint_blocks = checkpoint;
  const NetworkOutput out = net->forward(images, fo);
  const torch::Tensor loss = out.depth.to(torch::kFloat).mean() + out.depth_conf.to(torch::kFloat).log().mean() +
                             out.relative.rel_t.to(torch::kFloat).abs().sum() +
                             out.relative.rel_q.to(torch::kFloat).sum() +
                             out.relative.abs_pose_enc.to(torch::kFloat).sum();
  loss.backward();
  std::vector<torch::Tensor> grads;
  for (const auto& p : net->parameters()) grads.push_back(p.grad().defined() ? p.grad().clone() : torch::Tensor());
  return {loss.detach(), grads};
}

void ExpectSameGradients(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  int compared = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].defined(), b[i].defined()) << i;
    if (!a[i].defined()) continue;
    const double scale = a[i].abs().max().item<double>() + 1e-12;
    EXPECT_LE((a[i] - b[i]).abs().max().item<double>(), tol * scale) << "parameter " << i;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(ActivationCheckpoint, SameLossAndGradientsAsThePlainForward) {
  Da3Network net(LoadModelConfig(ParityCase("r3_tiny_a/model.json")));
  LoadCheckpoint(net, ParityCase("r3_tiny_a/weights.safetensors"));
  net->train();
  torch::manual_seed(2);
  const torch::Tensor images = torch::randn({2, 3, 3, 42, 56});
  const auto plain = LossAndGradients(net, images, false);
  const auto checkpointed = LossAndGradients(net, images, true);
  EXPECT_EQ(plain.first.item<double>(), checkpointed.first.item<double>());
  ExpectSameGradients(plain.second, checkpointed.second, 1e-6);

  // Under bf16 autocast the recomputation runs under the forward's autocast state, so the
  // gradients again match the plain bf16 run (to bf16 rounding of the reduction order).
  std::pair<torch::Tensor, std::vector<torch::Tensor>> plain16, checkpointed16;
  {
    const BfloatAutocast autocast(true, torch::Device(torch::kCPU));
    plain16 = LossAndGradients(net, images, false);
    checkpointed16 = LossAndGradients(net, images, true);
  }
  EXPECT_NE(plain16.first.item<double>(), plain.first.item<double>());  // autocast was on
  EXPECT_NEAR(plain16.first.item<double>(), checkpointed16.first.item<double>(),
              1e-6 * std::abs(plain16.first.item<double>()));
  ExpectSameGradients(plain16.second, checkpointed16.second, 1e-2);
}

TEST(ActivationCheckpoint, KeepsOnlyTheInputAndRecomputesInBackward) {
  const torch::Tensor w = torch::randn({8, 8}).requires_grad_(true);
  const torch::Tensor x = torch::randn({4, 8}).requires_grad_(true);
  int calls = 0;
  auto fn = [&](const torch::Tensor& in) {
    ++calls;
    return torch::tanh(torch::tanh(in.matmul(w)).matmul(w));
  };
  const torch::Tensor y = CheckpointedCall(fn, x);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(y.requires_grad());
  y.sum().backward();
  EXPECT_EQ(calls, 2);  // run again in the backward pass
  const torch::Tensor gx = x.grad().clone(), gw = w.grad().clone();
  x.mutable_grad() = torch::Tensor();
  w.mutable_grad() = torch::Tensor();
  fn(x).sum().backward();
  EXPECT_TRUE(torch::allclose(gx, x.grad(), 1e-6, 1e-7));
  EXPECT_TRUE(torch::allclose(gw, w.grad(), 1e-6, 1e-7));
  // Without gradients it is a plain call.
  torch::NoGradGuard no_grad;
  EXPECT_FALSE(CheckpointedCall(fn, x).requires_grad());
}

}  // namespace
}  // namespace rrr
