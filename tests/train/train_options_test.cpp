// Tests of train/train_options: the shipped configs load, and unknown keys, wrong types, bad values
// and a missing dataset root fail before training with an error naming the key.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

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
    const fs::path path =
        fs::temp_directory_path() /
        ("rrr_train_cfg_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + ".yaml");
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
  static std::string ReadAll(const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  fs::path previous_;
};

TEST_F(TrainOptionsTest, ShippedConfigsHoldThePaperSettings) {
  const TrainOptions tiny = LoadTrainOptions("configs/train/tiny_synthetic.yaml");
  EXPECT_EQ(tiny.data.dataset.name, "synthetic");
  EXPECT_EQ(tiny.device, "cpu");
  // The direction-balanced recipe: the tiny model and scenes, half of the clips backwards, two views
  // per clip (docs/training.md, "Does the model read image motion?").
  const TrainOptions balanced = LoadTrainOptions("configs/train/tiny_synthetic_balanced.yaml");
  EXPECT_EQ(balanced.model.config, tiny.model.config);
  EXPECT_EQ(balanced.data.dataset.params, tiny.data.dataset.params);
  EXPECT_EQ(balanced.data.reverse_probability, 0.5);
  EXPECT_EQ(balanced.data.views_max, 2);
  EXPECT_EQ(balanced.data.views_max_late, 2);
  EXPECT_EQ(balanced.steps, balanced.optimizer.schedule.total_steps);
  EXPECT_EQ(balanced.threads, 1);
  // Its stage B: the same problem on clips of 2-8 views under a 40-view budget, started from stage A.
  const TrainOptions multiview = LoadTrainOptions("configs/train/tiny_synthetic_multiview.yaml");
  EXPECT_EQ(multiview.data.dataset.params, balanced.data.dataset.params);
  EXPECT_EQ(multiview.data.reverse_probability, 0.5);
  EXPECT_EQ(multiview.data.views_min, 2);
  EXPECT_EQ(multiview.data.views_max, 8);
  EXPECT_EQ(multiview.data.views_per_batch, 40);
  EXPECT_TRUE(multiview.model.init_checkpoint.empty());  // the user passes stage A's file
  EXPECT_EQ(multiview.steps, multiview.optimizer.schedule.total_steps);
  EXPECT_EQ(multiview.threads, 1);
  // Its stage C (the bundled model): stage B's clips on 512 scenes, whose seeds 0-511 stay clear of
  // the held-out seeds from 1000 on, started from stage B.
  const TrainOptions many = LoadTrainOptions("configs/train/tiny_synthetic_many_scenes.yaml");
  EXPECT_EQ(many.model.config, tiny.model.config);
  EXPECT_EQ(many.data.dataset.params,
            (std::vector<std::string>{"scenes=512", "frames=24", "width=112", "height=84"}));
  EXPECT_EQ(many.data.reverse_probability, multiview.data.reverse_probability);
  EXPECT_EQ(many.data.views_min, multiview.data.views_min);
  EXPECT_EQ(many.data.views_max, multiview.data.views_max);
  EXPECT_EQ(many.data.views_per_batch, multiview.data.views_per_batch);
  EXPECT_EQ(many.data.strides, multiview.data.strides);
  EXPECT_TRUE(many.model.init_checkpoint.empty());  // the user passes stage B's file
  EXPECT_EQ(many.steps, many.optimizer.schedule.total_steps);
  EXPECT_EQ(many.threads, 1);
  EXPECT_EQ(many.loss.scene_scale, SceneScaleSource::kClipMean);  // the paper's losses
  EXPECT_EQ(many.loss.depth_normalization, DepthNormalization::kFrameMedian);
  // Stage D: stage C's data with depth and translations in one unit, the first frame's depth.
  const TrainOptions unit = LoadTrainOptions("configs/train/tiny_synthetic_scene_unit.yaml");
  EXPECT_EQ(unit.data.dataset.params, many.data.dataset.params);
  EXPECT_EQ(unit.data.views_max, many.data.views_max);
  EXPECT_EQ(unit.data.reverse_probability, many.data.reverse_probability);
  EXPECT_EQ(unit.loss.scene_scale, SceneScaleSource::kFirstFrame);
  EXPECT_EQ(unit.loss.depth_normalization, DepthNormalization::kSceneScale);
  EXPECT_TRUE(unit.model.init_checkpoint.empty());  // the user passes stage C's file
  EXPECT_EQ(unit.steps, unit.optimizer.schedule.total_steps);
  EXPECT_EQ(unit.threads, 1);
  // Stage E: stage D's losses on stream-shaped clips of 60-frame scenes.
  const TrainOptions stream = LoadTrainOptions("configs/train/tiny_synthetic_stream_clips.yaml");
  EXPECT_EQ(stream.data.dataset.params,
            (std::vector<std::string>{"scenes=512", "frames=60", "width=112", "height=84"}));
  EXPECT_EQ(stream.data.far_anchor_probability, 0.5);
  EXPECT_EQ(stream.data.far_anchor_max_gap, 48);
  EXPECT_EQ(stream.loss.scene_scale, unit.loss.scene_scale);
  EXPECT_EQ(stream.loss.depth_normalization, unit.loss.depth_normalization);
  EXPECT_TRUE(stream.model.init_checkpoint.empty());
  EXPECT_EQ(stream.steps, stream.optimizer.schedule.total_steps);
  EXPECT_EQ(stream.threads, 1);
  EXPECT_EQ(FailingKey(ReadAll("configs/train/tiny_synthetic_stream_clips.yaml"), {"data.far_anchor_max_gap=0"}),
            "data.far_anchor_max_gap");
  EXPECT_EQ(FailingKey(ReadAll("configs/train/tiny_synthetic_stream_clips.yaml"), {"data.far_anchor_probability=2"}),
            "data.far_anchor_probability");
  // Stage F (the bundled model): stage E's clips and losses at 168x126, up to 9 views (the
  // short-context stream's 8 context frames and the new one), strides 1-5, far anchors up to 59
  // frames back (the demo's 60 frames); the scenes are rendered at the training size.
  const TrainOptions hires = LoadTrainOptions("configs/train/tiny_synthetic_stream_clips_168.yaml");
  EXPECT_EQ(hires.model.config, tiny.model.config);
  EXPECT_EQ(hires.data.dataset.params,
            (std::vector<std::string>{"scenes=512", "frames=60", "width=168", "height=126"}));
  EXPECT_EQ(hires.data.image_width, 168);
  EXPECT_EQ(hires.data.image_height, 126);
  EXPECT_EQ(hires.data.views_max, 9);
  EXPECT_EQ(hires.data.views_max_late, 9);
  EXPECT_EQ(hires.data.strides, (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(hires.data.far_anchor_probability, stream.data.far_anchor_probability);
  EXPECT_EQ(hires.data.far_anchor_max_gap, 59);
  EXPECT_EQ(hires.data.reverse_probability, 0.5);
  EXPECT_EQ(hires.loss.scene_scale, SceneScaleSource::kFirstFrame);
  EXPECT_EQ(hires.loss.depth_normalization, DepthNormalization::kSceneScale);
  EXPECT_EQ(hires.optimizer.schedule.base_lr, 5e-5);
  EXPECT_TRUE(hires.model.init_checkpoint.empty());  // the user passes the previous run's file
  EXPECT_EQ(hires.steps, hires.optimizer.schedule.total_steps);
  EXPECT_EQ(hires.threads, 1);
  // The large configs read the paper's 15 datasets under data.data_root and need the DA3 teacher's
  // weights, which a user passes on the command line.
  const fs::path data_root = fs::temp_directory_path() / "rrr_train_cfg_datasets";
  const std::vector<std::string> names = {"ase",     "arkitscenes", "co3dv2",          "dl3dv",   "hypersim",
                                          "mapfree", "mvs_synth",   "omniworld_game",  "scannet", "scannetpp",
                                          "spring",  "tartanair",   "dynamic_replica", "vkitti2", "wildrgbd"};
  for (const std::string& name : names) fs::create_directories(data_root / name);
  const std::string teacher = (data_root / "da3_large.safetensors").string();
  std::ofstream(teacher) << "x";
  const std::vector<std::string> overrides = {"data.data_root=" + data_root.string(),
                                              "loss.depth_teacher.checkpoint=" + teacher};
  EXPECT_EQ(FailingKey("", {}), "data.dataset.name");
  for (const std::string config : {"configs/train/stage1_large.yaml", "configs/train/stage2_large.yaml"}) {
    const TrainOptions o = LoadTrainOptions(config, overrides);
    ASSERT_EQ(o.data.mixture.size(), 15u) << config;
    const std::vector<TrainDatasetEntry> datasets = o.data.Datasets();
    const std::set<std::string> synthetic = {"ase",    "hypersim",  "mvs_synth",       "omniworld_game",
                                             "spring", "tartanair", "dynamic_replica", "vkitti2"};
    for (std::size_t i = 0; i < names.size(); ++i) {
      EXPECT_EQ(datasets[i].dataset.name, names[i]);
      EXPECT_EQ(datasets[i].dataset.root, (data_root / names[i]).string());
      EXPECT_EQ(datasets[i].dataset.split, "train");
      EXPECT_EQ(datasets[i].depth_target, synthetic.count(names[i]) ? DepthTarget::kGroundTruth : DepthTarget::kTeacher)
          << names[i];
    }
    EXPECT_EQ(datasets[0].max_sequences, 2000);  // "the first 2,000 scenes" of AriaSyntheticENV
    EXPECT_TRUE(o.data.UsesDepthTeacher());
    EXPECT_EQ(o.precision, TrainPrecision::kBf16);
    EXPECT_TRUE(o.gradient_checkpointing);
    EXPECT_EQ(o.loss.depth_teacher.model_config, "configs/model/da3_large.yaml");
    // Without the teacher's weights the run fails before training, naming the key.
    EXPECT_EQ(FailingKey(ReadAll(config), {"data.data_root=" + data_root.string()}), "loss.depth_teacher.checkpoint");
    EXPECT_EQ(FailingKey(ReadAll(config), {"loss.depth_teacher.checkpoint=" + teacher}), "data.mixture[0].root");
  }
  const TrainOptions stage1 = LoadTrainOptions("configs/train/stage1_large.yaml", overrides);
  EXPECT_EQ(stage1.stage, 1);
  EXPECT_EQ(stage1.steps, 15000);
  EXPECT_EQ(stage1.optimizer.schedule.kind, LrScheduleKind::kConstant);
  EXPECT_DOUBLE_EQ(stage1.optimizer.schedule.base_lr, 1e-4);
  EXPECT_EQ(stage1.data.views_min, 4);
  EXPECT_EQ(stage1.data.views_max, 16);
  const TrainOptions stage2 = LoadTrainOptions("configs/train/stage2_large.yaml", overrides);
  EXPECT_EQ(stage2.steps, 25000);
  EXPECT_EQ(stage2.optimizer.schedule.kind, LrScheduleKind::kCosine);
  EXPECT_DOUBLE_EQ(stage2.optimizer.schedule.final_lr, 1e-5);
  EXPECT_EQ(stage2.optimizer.accumulation_steps, 2);
  EXPECT_EQ(stage2.data.views_max_late, 32);
  EXPECT_DOUBLE_EQ(stage2.data.curriculum_switch, 0.5);
  EXPECT_EQ(stage2.loss.pairs, SupervisedPairs::kCausal);
  EXPECT_DOUBLE_EQ(stage2.loss.alpha, 0.2);
  // The paper's dynamic batch (96 views per GPU with the teacher) and datasets at their own shapes.
  for (const TrainOptions* o : {&stage1, &stage2}) {
    EXPECT_EQ(o->data.views_per_batch, 96);
    EXPECT_EQ(o->data.ShapeOptions().mode, ClipShapeMode::kBuckets);
    EXPECT_EQ(o->data.long_side, 518);
    EXPECT_EQ(o->distributed.backend, BackendChoice::kAuto);
  }
  // Fine-tuning the official checkpoint on one frame-folder dataset.
  fs::create_directories(data_root / "my_scenes");
  const TrainOptions finetune = LoadTrainOptions(
      "configs/train/finetune_large.yaml",
      {"data.dataset.root=" + (data_root / "my_scenes").string(), "loss.depth_teacher.checkpoint=" + teacher});
  EXPECT_EQ(finetune.stage, 2);
  EXPECT_EQ(finetune.data.dataset.name, "frame_folder");
  EXPECT_EQ(finetune.data.ShapeOptions().mode, ClipShapeMode::kNative);
  EXPECT_EQ(finetune.model.trainable, stage2.model.trainable);
}

TEST_F(TrainOptionsTest, ShapeAndViewBudgetOptionsAreChecked) {
  const std::string base = "data:\n  dataset:\n    name: synthetic\nmodel:\n  config: configs/model/r3_small.yaml\n";
  EXPECT_EQ(FailingKey(base, {"data.shape=square"}), "data.shape");
  EXPECT_EQ(FailingKey(base, {"data.shape=buckets"}), "data.aspect_ratios");
  EXPECT_EQ(FailingKey(base, {"data.shape=buckets", "data.aspect_ratios=[1.333, 0]"}), "data.aspect_ratios");
  EXPECT_EQ(FailingKey(base, {"data.shape=native", "data.long_side=500"}), "data.long_side");
  EXPECT_EQ(FailingKey(base, {"data.shape=native", "data.long_side=518"}), "");
  EXPECT_EQ(FailingKey(base, {"data.views_per_batch=8"}), "data.views_per_batch");  // below views_max 16
  EXPECT_EQ(FailingKey(base, {"data.views_per_batch=-1"}), "data.views_per_batch");
  EXPECT_EQ(FailingKey(base, {"data.views_per_batch=24"}), "");
  EXPECT_EQ(FailingKey(base, {"distributed.backend=mpi"}), "distributed.backend");
  EXPECT_EQ(FailingKey(base, {"distributed.backend=nccl"}), "");  // checked against the device when the run starts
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
  EXPECT_EQ(FailingKey(base, {"data.depth_target=lidar"}), "data.depth_target");
  EXPECT_EQ(FailingKey(base, {"precision=fp16"}), "precision");
  EXPECT_EQ(FailingKey(base, {"data.reverse_probability=-0.1"}), "data.reverse_probability");
  EXPECT_EQ(FailingKey(base, {"gradient_checkpointing=sometimes"}), "gradient_checkpointing");
}

TEST_F(TrainOptionsTest, MixturesAndTheDepthTeacherFailNamingTheKey) {
  const std::string model = "model:\n  config: configs/model/r3_small.yaml\n";
  const std::string mixture = model +
                              "data:\n  mixture:\n"
                              "    - {name: synthetic, params: [scenes=2]}\n"
                              "    - {name: synthetic, weight: 3, params: [scenes=3, seed=100]}\n";
  EXPECT_EQ(FailingKey(mixture), "");
  const TrainOptions o = LoadTrainOptions(WriteConfig(mixture));
  ASSERT_EQ(o.data.Datasets().size(), 2u);
  EXPECT_EQ(o.data.Datasets()[1].weight, 3.0);
  EXPECT_EQ(o.data.Datasets()[1].dataset.split, "train");
  EXPECT_FALSE(o.data.UsesDepthTeacher());
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].weight=0"}), "data.mixture[1].weight");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[0].name=imagenet"}), "data.mixture[0].name");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].name=scannet"}), "data.mixture[1].root");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[0].depth_target=lidar"}), "data.mixture[0].depth_target");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].max_sequences=-2"}), "data.mixture[1].max_sequences");
  EXPECT_EQ(FailingKey(mixture + "    - {name: synthetic, wieght: 2}\n"), "data.mixture[2].wieght");
  EXPECT_EQ(FailingKey(mixture, {"data.dataset.name=synthetic"}), "data.dataset.name");  // both set
  // A teacher target needs the teacher's weights and model configuration (unless depth is off).
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].depth_target=teacher"}), "loss.depth_teacher.checkpoint");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].depth_target=teacher", "loss.depth_weight=0"}), "");
  const std::string weights = WriteConfig("not a checkpoint");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].depth_target=teacher", "loss.depth_teacher.checkpoint=" + weights}),
            "loss.depth_teacher.model_config");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].depth_target=teacher", "loss.depth_teacher.checkpoint=" + weights,
                                 "loss.depth_teacher.model_config=configs/model/da3_small.yaml"}),
            "");
  EXPECT_EQ(FailingKey(mixture, {"loss.depth_teacher.mask_quantile=1"}), "loss.depth_teacher.mask_quantile");
  // Depth in the translations' unit needs ground-truth depth: a teacher's depth has its own scale.
  EXPECT_EQ(FailingKey(mixture, {"loss.depth_normalization=scene_scale", "loss.scene_scale=first_frame"}), "");
  EXPECT_EQ(FailingKey(mixture, {"data.mixture[1].depth_target=teacher", "loss.depth_teacher.checkpoint=" + weights,
                                 "loss.depth_teacher.model_config=configs/model/da3_small.yaml",
                                 "loss.depth_normalization=scene_scale"}),
            "loss.depth_normalization");
  EXPECT_EQ(FailingKey(mixture, {"loss.depth_normalization=metric"}), "loss.depth_normalization");
  EXPECT_EQ(FailingKey(mixture, {"loss.scene_scale=last_frame"}), "loss.scene_scale");
}

}  // namespace
}  // namespace rrr
