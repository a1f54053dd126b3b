// Parity of eval/depth_metrics' scale-shift fit with torch::optim::Adam running CUT3R's loop
// (tools.py::absolute_value_scaling2) in float64 on the tests/data/depth_eval sequence.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>

#include "eval/depth_metrics.h"
#include "rrr/io/npy.h"

namespace rrr {
namespace {

TEST(DepthMetricsTorchParity, ScaleShiftEqualsTorchAdamLoop) {
  const std::string dir = std::string(RRR_TEST_DATA_DIR) + "/depth_eval";
  std::vector<double> pred, gt;
  for (int frame = 0; frame < 5; ++frame) {
    char name[32];
    std::snprintf(name, sizeof(name), "/%06d.npy", frame);
    const std::vector<double> g = ReadNpy(dir + "/gt" + name).ToFloat64();
    const std::vector<double> p = ReadNpy(dir + "/pred" + name).ToFloat64();
    for (size_t i = 0; i < g.size(); ++i) {
      if (g[i] > 0 && g[i] < 70) {
        pred.push_back(p[i]);
        gt.push_back(g[i]);
      }
    }
  }
  // CUT3R: s_init = median(gt) / median(pred) (torch.median: lower middle); Adam(lr=1e-4) on
  // sum |s p + t - g|; stop after the step whose loss is within 1e-6 of the previous one.
  const auto options = torch::TensorOptions().dtype(torch::kFloat64);
  const torch::Tensor p = torch::from_blob(pred.data(), {static_cast<int64_t>(pred.size())}, options).clone();
  const torch::Tensor g = torch::from_blob(gt.data(), {static_cast<int64_t>(gt.size())}, options).clone();
  const double s_init = (torch::median(g) / torch::median(p)).item<double>();
  torch::Tensor s = torch::tensor({s_init}, options.requires_grad(true));
  torch::Tensor t = torch::tensor({0.0}, options.requires_grad(true));
  torch::optim::Adam optimizer({s, t}, torch::optim::AdamOptions(1e-4));
  double previous = 0.0;
  for (int i = 0; i < 1000; ++i) {
    optimizer.zero_grad();
    torch::Tensor loss = torch::sum(torch::abs(s * p + t - g));
    loss.backward();
    optimizer.step();
    const double value = loss.item<double>();
    if (i > 0 && std::abs(previous - value) < 1e-6) break;
    previous = value;
  }
  DepthEvalOptions eval_options;
  eval_options.align = DepthAlignment::kScaleShift;
  eval_options.max_depth = 70.0;
  eval_options.clip_pred = 70.0;
  const DepthEvaluation evaluation = EvaluateDepthFolders(dir + "/pred", dir + "/gt", eval_options);
  EXPECT_NEAR(evaluation.average.scale, s.item<double>(), 1e-12 * std::abs(s.item<double>()));
  EXPECT_NEAR(evaluation.average.shift, t.item<double>(), 1e-10 * std::abs(t.item<double>()));
}

}  // namespace
}  // namespace rrr
