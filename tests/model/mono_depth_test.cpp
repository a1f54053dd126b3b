// tests/model/mono_depth_test: the DA3-Metric / DA3-Mono network (family da3_mono) against the
// official DA3 code's outputs on tests/data/parity/da3_metric_tiny_a (a tiny random-weight network
// on DA3METRIC-LARGE's code path; tools/parity/make_da3_metric_fixture.py), at the strict tolerance:
// backbone features, the DPT depth and sky outputs, the mono sky step's quantile and the final
// depth, on a non-square input (interpolated position embedding) and a square one. Also the sky
// step and the f / 300 rule on analytic cases, and the config and checkpoint errors.
#include <gtest/gtest.h>
#include <unistd.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "rrr/core/error.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/forward_export.h"
#include "rrr/model/mono_depth_network.h"
#include "tests/common/expect_error.h"
#include "tests/model/parity_util.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using testing::ExpectStrictClose;
using testing::ParityCase;

MonoDepthNetwork LoadFixtureNetwork() {
  MonoDepthNetwork net(LoadModelConfig(ParityCase("da3_metric_tiny_a/model.json")));
  const CheckpointLoadReport report = LoadCheckpoint(net, ParityCase("da3_metric_tiny_a/weights.safetensors"));
  EXPECT_EQ(report.prefix, "model.");
  EXPECT_EQ(report.loaded, 154);
  EXPECT_TRUE(report.ignored.empty());
  net->eval();
  return net;
}

void CompareCase(const MonoDepthNetwork& net, const std::string& input, const std::string& prefix) {
  const SafetensorsReader inputs(ParityCase("da3_metric_tiny_a/inputs.safetensors"));
  const SafetensorsReader ref(ParityCase("da3_metric_tiny_a/outputs.safetensors"));
  c10::InferenceMode inference;
  const MonoDepthOutput o = net->forward(LoadTensorF32(inputs, input));
  ExpectStrictClose(o.depth_head, LoadTensorF32(ref, prefix + "depth_head"), prefix + "depth_head");
  ExpectStrictClose(o.sky, LoadTensorF32(ref, prefix + "sky"), prefix + "sky");
  ASSERT_TRUE(o.sky_depth.defined()) << "the sky step must apply on this case";
  ExpectStrictClose(o.sky_depth.reshape({1}), LoadTensorF32(ref, prefix + "sky_max_depth"), prefix + "sky_max_depth");
  ExpectStrictClose(o.depth, LoadTensorF32(ref, prefix + "depth"), prefix + "depth");
  const std::vector<int> layers = net->config().backbone.out_layers;
  ASSERT_EQ(o.backbone.features.size(), layers.size());
  for (size_t k = 0; k < layers.size(); ++k) {
    const std::string key = prefix + "feat_" + std::to_string(layers[k]);
    ExpectStrictClose(o.backbone.features[k], LoadTensorF32(ref, key), key);
  }
  // The sky step changed pixels, all of them to the quantile.
  const torch::Tensor changed = o.depth != o.depth_head;
  EXPECT_GT(changed.sum().item<int64_t>(), 10);
  EXPECT_TRUE((o.sky.masked_select(changed) >= 0.3).all().item<bool>());
}

TEST(MonoDepthParity, NonSquareInputMatchesTheOfficialForward) {
  const MonoDepthNetwork net = LoadFixtureNetwork();
  CompareCase(net, "images", "");
}

TEST(MonoDepthParity, SquareInputMatchesTheOfficialForward) {
  const MonoDepthNetwork net = LoadFixtureNetwork();
  CompareCase(net, "images_square", "square/");
}

// `rrr forward` on a da3_mono config writes the reference's key names.
TEST(MonoDepthParity, ForwardExportWritesTheReferenceKeys) {
  ForwardExportOptions o;
  o.model_config = ParityCase("da3_metric_tiny_a/model.json");
  o.weights = ParityCase("da3_metric_tiny_a/weights.safetensors");
  o.inputs = ParityCase("da3_metric_tiny_a/inputs.safetensors");
  o.out = (fs::temp_directory_path() / ("rrr_mono_forward_" + std::to_string(::getpid()) + ".safetensors")).string();
  RunForwardExport(o);
  const SafetensorsReader ours(o.out);
  const SafetensorsReader ref(ParityCase("da3_metric_tiny_a/outputs.safetensors"));
  int compared = 0;
  for (const auto& info : ref.tensors()) {
    if (info.name.find('/') != std::string::npos) continue;
    ASSERT_NE(ours.Find(info.name), nullptr) << info.name;
    ExpectStrictClose(LoadTensorF32(ours, info.name), LoadTensorF32(ref, info.name), "rrr forward " + info.name);
    ++compared;
  }
  EXPECT_EQ(compared, 8);
  fs::remove(o.out);
}

TEST(MonoSkyStep, SkyPixelsTakeTheLinearQuantileOfTheOthers) {
  // 200 non-sky depths 1..200 and 20 sky pixels: rank 0.99 * 199 = 197.01 -> 198 + 0.01 * (199 - 198).
  torch::Tensor depth =
      torch::cat({torch::arange(1, 201, torch::kFloat32), torch::full({20}, 7.0f)}).view({1, 2, 11, 10});
  torch::Tensor sky = torch::cat({torch::zeros({200}), torch::full({20}, 0.3f)}).view({1, 2, 11, 10});
  torch::Tensor fill;
  const torch::Tensor out = FillSkyWithFarDepth(depth, sky, &fill);
  ASSERT_TRUE(fill.defined());
  EXPECT_NEAR(fill.item<double>(), 198.01, 1e-4);
  EXPECT_TRUE(torch::equal(out.view(-1).narrow(0, 0, 200), depth.view(-1).narrow(0, 0, 200)));
  EXPECT_TRUE((out.view(-1).narrow(0, 200, 20) == fill).all().item<bool>());
}

TEST(MonoSkyStep, TenOrFewerPixelsOnEitherSideLeaveTheDepth) {
  const torch::Tensor depth = torch::rand({1, 1, 10, 10}) + 1;
  torch::Tensor fill;
  torch::Tensor sky = torch::zeros({1, 1, 10, 10});
  sky.view(-1).narrow(0, 0, 10).fill_(1.0);  // 10 sky pixels: not more than 10
  EXPECT_TRUE(torch::equal(FillSkyWithFarDepth(depth, sky, &fill), depth));
  EXPECT_FALSE(fill.defined());
  sky.fill_(1.0);
  sky.view(-1).narrow(0, 0, 10).fill_(0.0);  // 10 non-sky pixels
  EXPECT_TRUE(torch::equal(FillSkyWithFarDepth(depth, sky, &fill), depth));
  EXPECT_FALSE(fill.defined());
}

TEST(MonoDepth, CanonicalDepthScalesByFocalOver300) {
  const torch::Tensor depth = torch::full({1, 2, 3, 4}, 2.0f);
  const torch::Tensor focal = torch::tensor({{300.0, 450.0}});
  const torch::Tensor metric = CanonicalToMetricDepth(depth, focal);
  EXPECT_FLOAT_EQ(metric[0][0][1][2].item<float>(), 2.0f);
  EXPECT_FLOAT_EQ(metric[0][1][2][3].item<float>(), 3.0f);
}

TEST(MonoDepth, ConfigsAndCheckpointsAreChecked) {
  ModelConfig config = LoadModelConfig(ParityCase("da3_metric_tiny_a/model.json"));
  EXPECT_THROW(Da3Network{config}, InputError);  // the single-frame family is not a Da3Network
  EXPECT_THROW(ParseModelConfig("family: da3_mono\ncamera:\n  decoder: none\nhead:\n  ray_branch: false\n", "t"),
               InputError);  // alt_start 8: cross-frame blocks
  EXPECT_THROW(ParseModelConfig("family: da3_mono\nbackbone:\n  alt_start: -1\n  cat_token: false\n"
                                "head:\n  ray_branch: false\n",
                                "t"),
               InputError);  // decoder absolute
  EXPECT_THROW(ParseModelConfig("family: r3\nbackbone:\n  alt_start: -1\ncamera:\n  decoder: relative\n", "t"),
               InputError);  // R^3 needs the camera token
  // A DA3-Large-shaped file is refused with the missing keys named.
  MonoDepthNetwork net(config);
  testing::ExpectInputErrorMentions([&] { LoadCheckpoint(net, ParityCase("da3_tiny_a/weights.safetensors")); },
                                    {"sky_output_conv2"}, "a DA3 checkpoint loaded into the metric network");
}

}  // namespace
}  // namespace rrr
