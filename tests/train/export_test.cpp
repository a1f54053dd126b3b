// tests/train/export_test: a training checkpoint exported to release safetensors loads back in
// rrr's checkpoint loader and gives bit-identical outputs on the r3_tiny_a parity inputs; names
// carry the official `da3.` prefix with the tied aux LayerNorm once, the model config is in the
// metadata, and f16 / bf16 exports hold the weights rounded to that dtype.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <unistd.h>

#include "rrr/core/error.h"
#include "rrr/core/options.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/forward_export.h"
#include "rrr/model/tensor_io.h"
#include "train/checkpoint.h"
#include "train/export.h"
#include "train/train_options.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

std::string ParityCase(const std::string& rel) { return std::string(RRR_TEST_DATA_DIR) + "/parity/" + rel; }

class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rrr_export_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A training checkpoint of the tiny model holding the fixture weights and some optimiser state.
    config_ = LoadModelConfig(ParityCase("r3_tiny_a/model.json"));
    network_ = Da3Network(config_);
    LoadCheckpoint(network_, ParityCase("r3_tiny_a/weights.safetensors"));
    torch::optim::AdamW adamw(network_->parameters(), torch::optim::AdamWOptions(1e-4));
    TrainOptions options;
    options.model.config = ParityCase("r3_tiny_a/model.json");
    TrainingState state;
    state.step = 7;
    state.options_yaml = ToYaml(options);
    checkpoint_ = CheckpointManager(Path("checkpoints"), 2).Save(*network_, adamw, state);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::string Forward(const std::string& weights, const std::string& out) const {
    ForwardExportOptions o;
    o.model_config = ParityCase("r3_tiny_a/model.json");
    o.weights = weights;
    o.inputs = ParityCase("r3_tiny_a/inputs.safetensors");
    o.out = Path(out);
    o.attention = GlobalAttentionMode::kCausal;
    RunForwardExport(o);
    return o.out;
  }

  fs::path dir_;
  ModelConfig config_;
  Da3Network network_{nullptr};
  std::string checkpoint_;
};

TEST_F(ExportTest, ExportedCheckpointGivesIdenticalOutputs) {
  const std::string exported = Path("export.safetensors");
  const int64_t written = ExportCheckpoint(checkpoint_, exported, ExportDtype::kF32);
  const SafetensorsReader file(exported);
  EXPECT_EQ(written, static_cast<int64_t>(file.tensors().size()));
  for (const auto& info : file.tensors()) EXPECT_EQ(info.name.compare(0, 4, "da3."), 0) << info.name;
  // The tied aux LayerNorm once, under copy 0.
  EXPECT_NE(file.Find("da3.head.scratch.output_conv2_aux.0.2.weight"), nullptr);
  EXPECT_EQ(file.Find("da3.head.scratch.output_conv2_aux.1.2.weight"), nullptr);
  ASSERT_EQ(file.metadata().count("rrr_model_config"), 1u);
  EXPECT_NE(file.metadata().at("rrr_model_config").find("relative"), std::string::npos);

  // Reloaded by rrr's loader: prefix detected, every parameter filled.
  Da3Network reloaded(config_);
  const CheckpointLoadReport report = LoadCheckpoint(reloaded, exported);
  EXPECT_EQ(report.prefix, "da3.");
  EXPECT_TRUE(report.ignored.empty());

  const SafetensorsReader ours(Forward(exported, "ours.safetensors"));
  const SafetensorsReader ref(Forward(ParityCase("r3_tiny_a/weights.safetensors"), "ref.safetensors"));
  ASSERT_EQ(ours.tensors().size(), ref.tensors().size());
  ASSERT_GT(ref.tensors().size(), 0u);
  for (const auto& info : ref.tensors()) {
    ASSERT_NE(ours.Find(info.name), nullptr) << info.name;
    EXPECT_TRUE(torch::equal(LoadTensorF32(ours, info.name), LoadTensorF32(ref, info.name))) << info.name;
  }
}

TEST_F(ExportTest, HalfPrecisionExportsHoldRoundedWeights) {
  for (const std::string dtype : {"f16", "bf16"}) {
    const std::string exported = Path("export_" + dtype + ".safetensors");
    ExportCheckpoint(checkpoint_, exported, EnumFromName<ExportDtype>("test", "dtype", dtype, ExportDtypeNames()));
    const SafetensorsReader file(exported);
    const auto* info = file.Find("da3.cam_dec.fc_rel_t.weight");
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->dtype, dtype == "f16" ? "F16" : "BF16");
    const torch::Tensor expected = network_->named_parameters()["cam_dec.fc_rel_t.weight"]
                                       .detach()
                                       .to(dtype == "f16" ? torch::kFloat16 : torch::kBFloat16)
                                       .to(torch::kFloat32);
    EXPECT_TRUE(torch::equal(LoadTensorF32(file, info->name), expected));
  }
  EXPECT_THROW(EnumFromName<ExportDtype>("--dtype", "dtype", "f8", ExportDtypeNames()), InputError);
}

}  // namespace
}  // namespace rrr
