// tests/model/checkpoint_config_test: model-config parsing errors, and checkpoint loading across
// the accepted key conventions (prefixes, one or four tied aux-LN copies, legacy fc_rel_conf,
// F16 storage), with every missing key and shape mismatch reported by name.
#include <gtest/gtest.h>
#include <unistd.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "rrr/core/error.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/model_config.h"
#include "tests/model/parity_util.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using testing::ParityCase;

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rrr_ckpt_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Rewrites a case's weights: rename(stored key) -> new key or "" to drop; optional F16 storage.
  void Rewrite(const std::string& src, const std::string& dst,
               const std::function<std::string(const std::string&)>& rename, bool as_f16 = false) {
    const SafetensorsReader reader(src);
    SafetensorsWriter writer;
    for (const auto& t : reader.tensors()) {
      const std::string name = rename(t.name);
      if (name.empty()) continue;
      const std::vector<float> v = reader.ReadFloat32(t.name);
      if (as_f16) {
        const torch::Tensor h = torch::from_blob(const_cast<float*>(v.data()), {static_cast<int64_t>(v.size())})
                                    .to(torch::kFloat16)
                                    .contiguous();
        writer.Add(name, "F16", t.shape, h.data_ptr(), h.numel() * 2);
      } else {
        writer.AddFloat32(name, t.shape, v.data());
      }
    }
    writer.Write(dst);
  }
  fs::path dir_;
};

std::string ReplacePrefix(const std::string& name, const std::string& from, const std::string& to) {
  return name.compare(0, from.size(), from) == 0 ? to + name.substr(from.size()) : name;
}

TEST_F(CheckpointTest, Da3FileAliasesTheTiedAuxNorm) {
  Da3Network net(LoadModelConfig(ParityCase("da3_tiny_a/model.json")));
  const CheckpointLoadReport report = LoadCheckpoint(net, ParityCase("da3_tiny_a/weights.safetensors"));
  EXPECT_EQ(report.prefix, "model.");
  EXPECT_EQ(report.aliased.size(), 6u);  // .1.2. .2.2. .3.2. x weight/bias
  EXPECT_TRUE(report.ignored.empty());
  const SafetensorsReader reader(ParityCase("da3_tiny_a/weights.safetensors"));
  for (const auto& item : net->named_parameters()) {
    if (item.key() == "head.scratch.output_conv2_aux.3.2.weight") {
      EXPECT_TRUE(torch::equal(item.value(), LoadTensorF32(reader, "model.head.scratch.output_conv2_aux.0.2.weight")));
    }
    if (item.key() == "backbone.pretrained.blocks.5.attn.qkv.weight") {
      EXPECT_TRUE(torch::equal(item.value(), LoadTensorF32(reader, "model." + item.key())));
    }
  }
}

TEST_F(CheckpointTest, R3PrefixesTiedCopiesLegacyConfidenceAndF16) {
  const std::string src = ParityCase("r3_tiny_a/weights.safetensors");
  Da3Network reference(LoadModelConfig(ParityCase("r3_tiny_a/model.json")));
  EXPECT_EQ(LoadCheckpoint(reference, src).prefix, "da3.");  // four tied copies stored
  const auto ref_params = reference->named_parameters();

  // model.-prefixed, one tied copy, no fc_rel_conf_t (legacy), stored as F16.
  const std::string variant = Path("legacy.safetensors");
  Rewrite(
      src, variant,
      [](const std::string& n) -> std::string {
        if (n.find("output_conv2_aux.1.2.") != std::string::npos ||
            n.find("output_conv2_aux.2.2.") != std::string::npos ||
            n.find("output_conv2_aux.3.2.") != std::string::npos || n.find("fc_rel_conf_t.") != std::string::npos) {
          return "";
        }
        return ReplacePrefix(n, "da3.", "model.");
      },
      /*as_f16=*/true);
  Da3Network net(LoadModelConfig(ParityCase("r3_tiny_a/model.json")));
  const CheckpointLoadReport report = LoadCheckpoint(net, variant);
  EXPECT_EQ(report.prefix, "model.");
  EXPECT_EQ(report.aliased.size(), 8u);  // 6 tied + fc_rel_conf_t weight / bias
  const auto params = net->named_parameters();
  const torch::Tensor conf_r = *params.find("cam_dec.fc_rel_conf.weight");
  EXPECT_TRUE(torch::equal(*params.find("cam_dec.fc_rel_conf_t.weight"), conf_r));
  // F16 storage: equal to the F32 weights rounded to half.
  const torch::Tensor w = *params.find("backbone.pretrained.blocks.5.attn.qkv.weight");
  const torch::Tensor w_ref = *ref_params.find("backbone.pretrained.blocks.5.attn.qkv.weight");
  EXPECT_TRUE(torch::equal(w, w_ref.to(torch::kFloat16).to(torch::kFloat32)));

  // Lightning-style net.da3. prefix and an extra unknown key (ignored with a warning).
  const std::string lightning = Path("net.safetensors");
  Rewrite(src, lightning, [](const std::string& n) { return "net." + n; });
  Da3Network net2(LoadModelConfig(ParityCase("r3_tiny_a/model.json")));
  const CheckpointLoadReport report2 = LoadCheckpoint(net2, lightning);
  EXPECT_EQ(report2.prefix, "net.da3.");
  const auto params2 = net2->named_parameters();
  EXPECT_TRUE(torch::equal(*params2.find("head.norm.weight"), *ref_params.find("head.norm.weight")));

  // Bare names.
  const std::string bare = Path("bare.safetensors");
  Rewrite(src, bare, [](const std::string& n) { return ReplacePrefix(n, "da3.", ""); });
  Da3Network net3(LoadModelConfig(ParityCase("r3_tiny_a/model.json")));
  EXPECT_EQ(LoadCheckpoint(net3, bare).prefix, "");
}

TEST_F(CheckpointTest, EveryMissingKeyAndShapeMismatchIsNamed) {
  const std::string src = ParityCase("da3_tiny_a/weights.safetensors");
  const std::string broken = Path("broken.safetensors");
  const SafetensorsReader reader(src);
  SafetensorsWriter writer;
  for (const auto& t : reader.tensors()) {
    if (t.name == "model.head.norm.bias" || t.name == "model.cam_dec.fc_t.weight") continue;
    std::vector<float> v = reader.ReadFloat32(t.name);
    std::vector<int64_t> shape = t.shape;
    if (t.name == "model.backbone.pretrained.pos_embed") {  // a 6x6 grid instead of 7x7
      shape = {1, 37, shape[2]};
      v.resize(37 * shape[2]);
    }
    writer.AddFloat32(t.name, shape, v.data());
  }
  writer.AddFloat32("model.some.extra.key", {1}, std::vector<float>{1.f}.data());
  writer.Write(broken);
  Da3Network net(LoadModelConfig(ParityCase("da3_tiny_a/model.json")));
  try {
    LoadCheckpoint(net, broken);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(broken), std::string::npos) << m;
    EXPECT_NE(m.find("2 missing key(s) and 1 shape mismatch(es)"), std::string::npos) << m;
    EXPECT_NE(m.find("missing: model.head.norm.bias"), std::string::npos) << m;
    EXPECT_NE(m.find("missing: model.cam_dec.fc_t.weight"), std::string::npos) << m;
    EXPECT_NE(m.find("model.backbone.pretrained.pos_embed is [1, 37, 64], the network needs [1, 50, 64]"),
              std::string::npos)
        << m;
  }
}

TEST_F(CheckpointTest, ModelConfigErrorsNameTheKey) {
  const ModelConfig da3 = LoadModelConfig(ParityCase("da3_tiny_a/model.json"));
  EXPECT_EQ(da3.backbone.embed_dim, 64);
  EXPECT_EQ(da3.backbone.out_layers, (std::vector<int>{5, 7, 8, 9}));
  EXPECT_EQ(da3.camera.encoder.hidden, 32);
  EXPECT_EQ(da3.head.dim_in, 128);
  EXPECT_EQ(da3.backbone.NumGlobalBlocks(), 3);
  const ModelConfig r3 = LoadModelConfig(ParityCase("r3_tiny_a/model.json"));
  EXPECT_TRUE(r3.relative());
  EXPECT_FALSE(r3.camera.encoder.enabled());

  auto expect_error = [&](const std::string& text, const std::string& fragment) {
    const std::string path = Path("bad.yaml");
    std::ofstream(path) << text;
    try {
      LoadModelConfig(path);
      FAIL() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_error("family: da3\nbackbone: {embed_dimm: 64}\n", "embed_dimm");
  expect_error("family: da3\nbackbone: {embed_dim: sixty}\n", "backbone.embed_dim");
  expect_error("family: da3\nhead: {out_channels: [1, 2]}\n", "head.out_channels");
  expect_error("family: r3\ncamera: {decoder: absolute}\n", "camera.decoder");
  expect_error("family: da3\nbackbone: {out_layers: [3, 2, 5, 7]}\n", "backbone.out_layers");
  expect_error("family: da3\nbackbone: {embed_dim: 60, num_heads: 16}\n", "backbone.num_heads");
}

}  // namespace
}  // namespace rrr
