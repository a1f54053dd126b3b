// Tests of train/train_options: the shipped configs load, and unknown keys, wrong types, bad values
// and a missing dataset root fail before training with an error naming the key.
#include <chrono>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "train/train_options.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

// The shipped configs name model files relative to the repository root.
class TrainOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    previous_ = fs::current_path();
    fs::current_path(fs::path(RRR_TEST_DATA_DIR).parent_path().parent_path());
  }
  void TearDown() override { fs::current_path(previous_); }

  std::string WriteConfig(const std::string& text) {
    const fs::path path = fs::temp_directory_path() /
                          ("rrr_train_cfg_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) +
                           ".yaml");
    std::ofstream(path) << text;
    return path.string();
  }
  // The location of the InputError that loading `text` raises ("" when it loads).
  std::string FailingKey(const std::string& text, const std::vector<std::string>& overrides = {}) {
    try {
      LoadTrainOptions(WriteConfig(text), overrides);
    } catch (const InputError& e) {
      return e.location();
    }
    return "";
  }
  fs::path previous_;
};

TEST_F(TrainOptionsTest, ShippedConfigsHoldThePaperSettings) {
  const TrainOptions tiny = LoadTrainOptions("configs/train/tiny_synthetic.yaml");
  EXPECT_EQ(tiny.data.dataset.name, "synthetic");
  EXPECT_EQ(tiny.device, "cpu");
  // The large configs need a dataset root, which a user passes on the command line.
  const std::string root = fs::temp_directory_path().string();
  const TrainOptions stage1 = LoadTrainOptions("configs/train/stage1_large.yaml", {"data.dataset.root=" + root});
  EXPECT_EQ(stage1.stage, 1);
  EXPECT_EQ(stage1.steps, 15000);
  EXPECT_EQ(stage1.optimizer.schedule.kind, "constant");
  EXPECT_DOUBLE_EQ(stage1.optimizer.schedule.base_lr, 1e-4);
  EXPECT_EQ(stage1.data.views_min, 4);
  EXPECT_EQ(stage1.data.views_max, 16);
  const TrainOptions stage2 = LoadTrainOptions("configs/train/stage2_large.yaml", {"data.dataset.root=" + root});
  EXPECT_EQ(stage2.steps, 25000);
  EXPECT_EQ(stage2.optimizer.schedule.kind, "cosine");
  EXPECT_DOUBLE_EQ(stage2.optimizer.schedule.final_lr, 1e-5);
  EXPECT_EQ(stage2.optimizer.accumulation_steps, 2);
  EXPECT_EQ(stage2.data.views_max_late, 32);
  EXPECT_DOUBLE_EQ(stage2.data.curriculum_switch, 0.5);
  EXPECT_EQ(stage2.loss.pairs, "causal");
  EXPECT_DOUBLE_EQ(stage2.loss.alpha, 0.2);
}

TEST_F(TrainOptionsTest, BadConfigsFailNamingTheKey) {
  const std::string base = "data:\n  dataset:\n    name: synthetic\nmodel:\n  config: configs/model/r3_small.yaml\n";
  EXPECT_EQ(FailingKey(base), "");
  EXPECT_EQ(FailingKey(base + "optimizer:\n  acumulation_steps: 2\n"), "optimizer.acumulation_steps");
  EXPECT_EQ(FailingKey(base + "steps: many\n"), "steps");
  EXPECT_EQ(FailingKey(base + "optimizer:\n  schedule:\n    kind: linear\n"), "optimizer.schedule.kind");
  EXPECT_EQ(FailingKey(base, {"data.views_max=2"}), "data.views_max");
  EXPECT_EQ(FailingKey(base, {"data.image_width=100"}), "data.image_width");
  EXPECT_EQ(FailingKey(base, {"data.dataset.name=scannet"}), "data.dataset.root");
  EXPECT_EQ(FailingKey(base, {"data.dataset.name=scannet", "data.dataset.root=/nonexistent/rrr/scannet"}),
            "data.dataset.root");
  EXPECT_EQ(FailingKey(base, {"data.dataset.name=imagenet"}), "data.dataset.name");
  EXPECT_EQ(FailingKey("model:\n  config: configs/model/r3_small.yaml\n"), "data.dataset.name");
  EXPECT_EQ(FailingKey(base, {"model.config=configs/model/none.yaml"}), "model.config");
  EXPECT_EQ(FailingKey(base, {"data.strides=[1,0]"}), "data.strides");
  EXPECT_EQ(FailingKey(base, {"data.strides=[]"}), "data.strides");
  EXPECT_EQ(FailingKey(base, {"loss.absolute_pose_weight=-1"}), "loss.absolute_pose_weight");
  EXPECT_EQ(FailingKey(base, {"data.strides=[2, 4]", "loss.absolute_pose_weight=0.5"}), "");
}

}  // namespace
}  // namespace rrr
