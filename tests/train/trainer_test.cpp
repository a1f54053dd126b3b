// tests/train/trainer_test: the training loop on a tiny R^3 network (the r3_tiny_a parity model)
// and procedural synthetic scenes on the CPU: the loss falls when one batch is trained on
// repeatedly (stage 1 and stage 2), and a run stopped at a checkpoint and resumed reproduces the
// uninterrupted run's step losses (1e-6 relative) and final weights; from the seeded initialisation the tiny
// R^3 of configs/model/r3_tiny.yaml fits one batch of pairs. Datasets of different aspect ratios (one
// of them TartanAir in its real layout) train in one run without mixing shapes in a batch; a view
// budget packs clips up to it; two Gloo ranks equal one process with the same global batch.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include "rrr/io/npy.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/autocast.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"
#include "rrr/model/tensor_io.h"
#include "tests/common/child_process.h"
#include "train/depth_teacher.h"
#include "train/memory_estimate.h"
#include "train/trainer.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

std::string ParityCase(const std::string& rel) { return std::string(RRR_TEST_DATA_DIR) + "/parity/" + rel; }

class TrainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rrr_trainer_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // Trains `o` into the folder `name` (a fresh run).
  TrainerResult Run(const TrainOptions& o, const std::string& name) const {
    TrainerControls c;
    c.out_dir = Path(name);
    return RunTraining(o, c);
  }

  // 56x42 synthetic clips of 3-4 views, 2 clips per batch, the tiny R^3 model from its fixture weights.
  static TrainOptions TinyOptions(int stage, int64_t steps) {
    TrainOptions o;
    o.stage = stage;
    o.steps = steps;
    o.seed = 3;
    o.model.config = ParityCase("r3_tiny_a/model.json");
    o.model.init_checkpoint = ParityCase("r3_tiny_a/weights.safetensors");
    o.model.trainable = {"^backbone\\.pretrained\\.blocks\\.", "^cam_dec\\.", "^head\\."};
    o.data.dataset.name = "synthetic";
    o.data.dataset.split = "train";
    o.data.dataset.params = {"scenes=2", "frames=8", "width=56", "height=42"};
    o.data.clips_per_batch = 2;
    o.data.views_min = 3;
    o.data.views_max = 4;
    o.data.views_max_late = 4;
    o.data.image_width = 56;
    o.data.image_height = 42;
    o.optimizer.weight_decay = 0.0;
    o.optimizer.schedule.kind = LrScheduleKind::kConstant;
    o.optimizer.schedule.base_lr = 1e-3;
    o.optimizer.schedule.total_steps = steps;
    o.checkpoint.every = 2;
    o.checkpoint.keep_last = 3;
    o.log.every = 1;
    o.log.progress = false;
    return o;
  }
  // Replaces the dataset of `o` with a mixture of two synthetic datasets of `scenes` 56x42 scenes of
  // 8 frames each, the second from seed `second_seed`.
  static void UseTwoSyntheticDatasets(TrainOptions& o, int scenes, int second_seed) {
    const std::vector<std::string> params = {"scenes=" + std::to_string(scenes), "frames=8", "width=56", "height=42"};
    o.data.dataset = DatasetOptions();
    o.data.mixture.resize(2);
    o.data.mixture[0].dataset.name = o.data.mixture[1].dataset.name = "synthetic";
    o.data.mixture[0].dataset.params = o.data.mixture[1].dataset.params = params;
    o.data.mixture[1].dataset.params.push_back("seed=" + std::to_string(second_seed));
  }
  fs::path dir_;
};

void ExpectLossFalls(const TrainerResult& r) {
  ASSERT_GE(r.step_losses.size(), 2u);
  for (double l : r.step_losses) EXPECT_TRUE(std::isfinite(l));
  const double first = r.step_losses.front(), last = r.step_losses.back();
  ::testing::Test::RecordProperty("first_loss", std::to_string(first));
  ::testing::Test::RecordProperty("last_loss", std::to_string(last));
  // The decrease must be well above float noise: at least 5% of the loss's magnitude.
  EXPECT_LT(last, first - 0.05 * std::abs(first)) << "first " << first << " last " << last;
}

TEST_F(TrainerTest, Stage2LossFallsOnAFixedBatch) {
  TrainOptions o = TinyOptions(2, 8);
  TrainerControls c;
  c.out_dir = Path("run");
  c.fixed_batch = true;
  const TrainerResult r = RunTraining(o, c);
  ExpectLossFalls(r);
  EXPECT_EQ(r.steps_done, 8);
  EXPECT_GT(r.trainable_parameters, 0);
  EXPECT_LT(r.trainable_parameters, r.total_parameters);  // the patch embed etc. stay frozen
  // Final weights in the export format, one metrics record per step.
  ASSERT_EQ(r.final_weights, Path("run/final.safetensors"));
  const SafetensorsReader weights(r.final_weights);
  EXPECT_NE(weights.Find("da3.cam_dec.fc_rel_t.weight"), nullptr);
  EXPECT_TRUE(fs::exists(Path("run/metrics.jsonl")));
}

TEST_F(TrainerTest, Stage1LossFallsOnAFixedBatch) {
  TrainOptions o = TinyOptions(1, 8);
  TrainerControls c;
  c.out_dir = Path("run");
  c.fixed_batch = true;
  ExpectLossFalls(RunTraining(o, c));
}

// The mean over the logged steps [first, last] of one loss term in DIR/metrics.jsonl.
double MeanLoggedLoss(const std::string& log_path, const std::string& term, int64_t first, int64_t last) {
  std::ifstream in(log_path);
  std::string line;
  double sum = 0.0;
  int count = 0;
  while (std::getline(in, line)) {
    const nlohmann::json record = nlohmann::json::parse(line);
    const int64_t step = record.at("step").get<int64_t>();
    if (step < first || step > last) continue;
    sum += record.at("losses").at(term).get<double>();
    ++count;
  }
  EXPECT_GT(count, 0) << term << " not logged in steps " << first << ".." << last;
  return count > 0 ? sum / count : 0.0;
}

// loss.absolute_pose_weight adds the stage-1 absolute-pose loss of the relative decoder's absolute
// branch to stage 2: at the first step (same weights, same batch) the total grows by exactly the
// logged abs_pose term times its weight, and nothing else changes.
TEST_F(TrainerTest, Stage2AbsolutePoseTermAddsToTheTotal) {
  TrainOptions o = TinyOptions(2, 1);
  o.checkpoint.every = 100;
  const TrainerResult plain = Run(o, "plain");
  o.loss.absolute_pose_weight = 0.5;
  const TrainerResult with_abs = Run(o, "with_abs");
  const double abs_pose = MeanLoggedLoss(Path("with_abs/metrics.jsonl"), "abs_pose", 1, 1);
  EXPECT_GT(abs_pose, 0.0);
  EXPECT_NEAR(MeanLoggedLoss(Path("with_abs/metrics.jsonl"), "rot", 1, 1),
              MeanLoggedLoss(Path("plain/metrics.jsonl"), "rot", 1, 1), 1e-7);
  ASSERT_EQ(plain.step_losses.size(), 1u);
  ASSERT_EQ(with_abs.step_losses.size(), 1u);
  EXPECT_NEAR(with_abs.step_losses[0], plain.step_losses[0] + 0.5 * abs_pose, 1e-6);
}

// loss.depth_normalization scene_scale changes only the depth term; loss.scene_scale first_frame
// changes the translation terms (and so the total) but neither rotation nor the median-normalised
// depth, which do not see s.
TEST_F(TrainerTest, SceneUnitOptionsChangeOnlyTheTermsThatSeeTheScale) {
  TrainOptions o = TinyOptions(2, 1);
  o.checkpoint.every = 100;
  o.loss.absolute_pose_weight = 0.5;
  Run(o, "paper");
  o.loss.depth_normalization = DepthNormalization::kSceneScale;
  Run(o, "depth_in_s");
  o.loss.depth_normalization = DepthNormalization::kFrameMedian;
  o.loss.scene_scale = SceneScaleSource::kFirstFrame;
  Run(o, "first_frame");
  auto logged = [&](const std::string& run, const std::string& term) {
    return MeanLoggedLoss(Path(run + "/metrics.jsonl"), term, 1, 1);
  };
  for (const std::string term : {"rot", "trans", "focal", "abs_pose"}) {
    EXPECT_EQ(logged("depth_in_s", term), logged("paper", term)) << term;
  }
  EXPECT_GT(std::abs(logged("depth_in_s", "depth_l1") - logged("paper", "depth_l1")), 1e-4);
  for (const std::string term : {"rot", "focal", "depth_l1"}) {
    EXPECT_EQ(logged("first_frame", term), logged("paper", term)) << term;
  }
  EXPECT_GT(std::abs(logged("first_frame", "trans_l1") - logged("paper", "trans_l1")), 1e-6);
}

// precision: bf16 runs the forward under bf16 autocast: the first step's losses differ from fp32's
// (autocast is on) by bf16 rounding only, and a few steps train (finite, falling on a fixed batch).
TEST_F(TrainerTest, Bf16AutocastStepMatchesFp32ToBf16Rounding) {
  TrainOptions o = TinyOptions(2, 1);
  o.checkpoint.every = 100;
  Run(o, "fp32");
  o.precision = TrainPrecision::kBf16;
  const TrainerResult bf16 = Run(o, "bf16");
  ASSERT_EQ(bf16.step_losses.size(), 1u);
  for (const std::string term : {"rot_l1", "trans_l1", "focal", "depth_l1"}) {
    const double a = MeanLoggedLoss(Path("fp32/metrics.jsonl"), term, 1, 1);
    const double b = MeanLoggedLoss(Path("bf16/metrics.jsonl"), term, 1, 1);
    EXPECT_NE(a, b) << term << ": autocast did not change the forward";
    EXPECT_NEAR(b, a, 0.05 * std::abs(a) + 1e-3) << term;
  }
  EXPECT_FALSE(AutocastState::Current().cpu);  // the guard restored the state
  o.steps = 8;
  o.optimizer.schedule.total_steps = 8;
  TrainerControls c;
  c.out_dir = Path("bf16_fixed");
  c.fixed_batch = true;
  ExpectLossFalls(RunTraining(o, c));
}

// The DA3 depth teacher (da3_tiny_a's weights): its depth is the network's full-attention depth, its
// mask keeps each frame's pixels at or above the confidence quantile, and Targets replaces only the
// flagged clips.
TEST_F(TrainerTest, DepthTeacherGivesTheFrozenNetworksDepthAndAConfidenceMask) {
  TrainDepthTeacherOptions options;
  options.checkpoint = ParityCase("da3_tiny_a/weights.safetensors");
  options.model_config = ParityCase("da3_tiny_a/model.json");
  options.mask_quantile = 0.25;
  const DepthTeacher teacher(options, torch::kCPU);
  torch::manual_seed(5);
  ClipTensors batch;
  batch.images = torch::randn({3, 2, 3, 42, 56});
  batch.depth = torch::rand({3, 2, 42, 56}) + 1.0;
  batch.mask = torch::ones({3, 2, 42, 56}, torch::kBool);
  const TeacherDepth predicted = teacher.Predict(batch.images);
  Da3Network reference(LoadModelConfig(options.model_config));
  LoadCheckpoint(reference, options.checkpoint);
  reference->eval();
  torch::NoGradGuard no_grad;
  NetworkForwardOptions forward;
  forward.compute_ray = false;
  const NetworkOutput out = reference->forward(batch.images, forward);
  EXPECT_TRUE(torch::equal(predicted.depth, out.depth));
  ASSERT_EQ(predicted.mask.sizes(), out.depth_conf.sizes());
  for (int64_t b = 0; b < 3; ++b) {
    for (int64_t f = 0; f < 2; ++f) {
      const double kept = predicted.mask[b][f].to(torch::kDouble).mean().item<double>();
      EXPECT_NEAR(kept, 0.75, 2.0 / (42 * 56)) << b << " " << f;
      const torch::Tensor conf = out.depth_conf[b][f];
      // Every kept pixel is at least as confident as every dropped one.
      EXPECT_GE(conf.masked_select(predicted.mask[b][f]).min().item<float>(),
                conf.masked_select(~predicted.mask[b][f]).max().item<float>());
    }
  }
  // Under the run's bf16 precision: fp32 outputs, bf16 rounding away from the fp32 teacher.
  const DepthTeacher teacher16(options, torch::kCPU, /*bf16=*/true);
  const TeacherDepth predicted16 = teacher16.Predict(batch.images);
  EXPECT_EQ(predicted16.depth.scalar_type(), torch::kFloat32);
  EXPECT_FALSE(torch::equal(predicted16.depth, predicted.depth));
  EXPECT_LT(((predicted16.depth - predicted.depth).abs() / predicted.depth).median().item<double>(), 0.05);
  EXPECT_FALSE(AutocastState::Current().cpu);
  const TeacherDepth targets = teacher.Targets(batch, {false, true, false});
  EXPECT_TRUE(torch::equal(targets.depth[0], batch.depth[0]));
  EXPECT_TRUE(torch::equal(targets.mask[2], batch.mask[2]));
  EXPECT_TRUE(torch::equal(targets.depth[1], teacher.Predict(batch.images.narrow(0, 1, 1)).depth[0]));
  EXPECT_FALSE(torch::equal(targets.mask[1], batch.mask[1]));
}

// A two-dataset mixture whose second dataset takes its depth from the teacher: the first step's pose
// terms equal those of the same run on ground truth (the teacher touches only depth), its depth term
// does not.
TEST_F(TrainerTest, MixtureWithATeacherDatasetChangesOnlyTheDepthTerm) {
  TrainOptions o = TinyOptions(2, 1);
  o.checkpoint.every = 100;
  UseTwoSyntheticDatasets(o, 2, 500);
  o.data.clips_per_batch = 4;
  o.loss.depth_teacher.checkpoint = ParityCase("da3_tiny_a/weights.safetensors");
  o.loss.depth_teacher.model_config = ParityCase("da3_tiny_a/model.json");
  Run(o, "ground_truth");
  o.data.mixture[1].depth_target = DepthTarget::kTeacher;
  Run(o, "teacher");
  for (const std::string term : {"rot", "trans", "focal"}) {
    EXPECT_EQ(MeanLoggedLoss(Path("teacher/metrics.jsonl"), term, 1, 1),
              MeanLoggedLoss(Path("ground_truth/metrics.jsonl"), term, 1, 1))
        << term;
  }
  EXPECT_GT(std::abs(MeanLoggedLoss(Path("teacher/metrics.jsonl"), "depth_l1", 1, 1) -
                     MeanLoggedLoss(Path("ground_truth/metrics.jsonl"), "depth_l1", 1, 1)),
            1e-4);
}

// A mixture run resumed after step 2 continues the same data order across several mixture epochs
// (one 8-frame scene per dataset gives two or three clips per epoch).
TEST_F(TrainerTest, ResumedMixtureRunReproducesTheUninterruptedOne) {
  TrainOptions o = TinyOptions(2, 5);
  UseTwoSyntheticDatasets(o, 1, 300);
  o.data.mixture[1].weight = 2.0;
  o.loss.depth_weight = 0.0;
  const TrainerResult a = Run(o, "whole");
  ASSERT_EQ(a.step_losses.size(), 5u);
  TrainerControls part;
  part.out_dir = Path("part");
  part.stop_after_step = 2;
  RunTraining(o, part);
  part.stop_after_step = -1;
  const TrainerResult b = RunTraining(o, part);
  EXPECT_EQ(b.first_step, 2);
  ASSERT_EQ(b.step_losses.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.step_losses[i], a.step_losses[2 + i], 1e-6 * std::abs(a.step_losses[2 + i])) << "step " << 2 + i;
  }
  EXPECT_NE(a.step_losses[2], a.step_losses[3]);
}

// From the seeded initialisation (no init checkpoint) the relative head of configs/model/r3_tiny.yaml
// must be able to fit one batch. With N(0, 0.02) on every matrix it could not: the camera heads'
// linear maps of width 256 shrank the signal ~3x each and the pair head settled on the best constant
// edge (this batch: rotation L1 0.29 -> 0.21 in 80 steps; the tiny config's first batch: 0.146 ->
// 0.128 in 200). With the heads' LeCun init: 0.22 -> 0.04 in 120 steps.
TEST_F(TrainerTest, FromScratchTinyModelFitsOneBatchOfPairs) {
  TrainOptions o = TinyOptions(2, 120);
  o.model.config = std::string(RRR_TEST_DATA_DIR) + "/../../configs/model/r3_tiny.yaml";
  o.model.init_checkpoint.clear();
  o.model.trainable = {"^backbone\\.", "^head\\.", "^cam_dec\\."};
  o.data.dataset.params = {"scenes=4", "frames=24", "width=112", "height=84"};
  o.data.clips_per_batch = 4;
  o.data.views_min = o.data.views_max = o.data.views_max_late = 8;
  o.data.image_width = 112;
  o.data.image_height = 84;
  o.loss.depth_weight = 0.0;
  o.optimizer.schedule.kind = LrScheduleKind::kCosine;
  o.optimizer.schedule.final_lr = 5e-5;
  o.optimizer.schedule.warmup_steps = 20;
  o.optimizer.grad_clip_norm = 1.0;
  o.checkpoint.every = 1000;
  TrainerControls c;
  c.out_dir = Path("run");
  c.fixed_batch = true;
  RunTraining(o, c);
  const double start = MeanLoggedLoss(Path("run/metrics.jsonl"), "rot_l1", 1, 5);
  const double end = MeanLoggedLoss(Path("run/metrics.jsonl"), "rot_l1", 116, 120);
  ::testing::Test::RecordProperty("rot_l1_start", std::to_string(start));
  ::testing::Test::RecordProperty("rot_l1_end", std::to_string(end));
  EXPECT_LT(end, 0.4 * start) << "rotation L1 " << start << " -> " << end;
}

TEST_F(TrainerTest, ResumedRunReproducesTheUninterruptedOne) {
  const TrainOptions o = TinyOptions(2, 5);
  TrainerControls whole;
  whole.out_dir = Path("whole");
  const TrainerResult a = RunTraining(o, whole);
  ASSERT_EQ(a.step_losses.size(), 5u);

  TrainerControls part;
  part.out_dir = Path("part");
  part.stop_after_step = 3;  // checkpoint written at 3 (not a multiple of every = 2)
  const TrainerResult b1 = RunTraining(o, part);
  ASSERT_EQ(b1.step_losses.size(), 3u);
  EXPECT_TRUE(b1.final_weights.empty());
  part.stop_after_step = -1;
  const TrainerResult b2 = RunTraining(o, part);
  EXPECT_EQ(b2.first_step, 3);
  ASSERT_EQ(b2.step_losses.size(), 2u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(b1.step_losses[i], a.step_losses[i], 1e-6 * std::abs(a.step_losses[i])) << "step " << i;
  }
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(b2.step_losses[i], a.step_losses[3 + i], 1e-6 * std::abs(a.step_losses[3 + i])) << "step " << 3 + i;
  }
  // Different data per step (not a fixed batch): the losses are not all equal.
  EXPECT_NE(a.step_losses[0], a.step_losses[1]);
  const SafetensorsReader wa(a.final_weights), wb(b2.final_weights);
  ASSERT_EQ(wa.tensors().size(), wb.tensors().size());
  double max_diff = 0;
  for (const auto& info : wa.tensors()) {
    max_diff =
        std::max(max_diff, (LoadTensorF32(wa, info.name) - LoadTensorF32(wb, info.name)).abs().max().item<double>());
  }
  EXPECT_LT(max_diff, 1e-6);
}

// ---------------------------------------------------------------- datasets at their own shapes

// Writes a TartanAir v1 trajectory in the dataset's real layout (640x480 PNG images, .npy depth,
// NED pose_left.txt): a camera moving forward and sideways in front of a textured wall 4 m away.
void WriteTartanAirSequence(const std::string& dir, int frames) {
  std::string poses;
  for (int i = 0; i < frames; ++i) {
    // NED body: x forward, y right, z down; identity orientation, moving forward and right.
    poses += std::to_string(0.05 * i) + " " + std::to_string(0.02 * i) + " 0 0 0 0 1\n";
    cv::Mat image(480, 640, CV_8UC3);
    for (int r = 0; r < 480; ++r) {
      for (int c = 0; c < 640; ++c) {
        const int u = c + 6 * i;
        image.at<cv::Vec3b>(r, c) =
            cv::Vec3b(static_cast<uchar>((u * 7 + r * 3) % 256), static_cast<uchar>((u / 8 * 37) % 256),
                      static_cast<uchar>((r / 8 * 53 + u) % 256));
      }
    }
    char stem[32];
    std::snprintf(stem, sizeof(stem), "%06d_left", i);
    fs::create_directories(dir + "/image_left");
    fs::create_directories(dir + "/depth_left");
    cv::imwrite(dir + "/image_left/" + stem + ".png", image);
    std::vector<float> depth(480 * 640, 4.0f - 0.05f * i);
    WriteNpy(dir + "/depth_left/" + std::string(stem) + "_depth.npy", MakeNpyFloat32({480, 640}, depth.data()));
  }
  std::ofstream(dir + "/pose_left.txt") << poses;
}

// A mixture of three datasets of two aspect ratios: synthetic scenes at 4:3 and 16:9, and a
// TartanAir trajectory (4:3, 640x480) read from its real files. shape: native at long side 56 gives
// 56x42 and 56x28; both are trained in one run, and no micro-batch mixes them.
TEST_F(TrainerTest, DatasetsOfDifferentAspectRatiosTrainInOneRunWithoutMixingShapes) {
  WriteTartanAirSequence(Path("tartanair/office/Easy/P000"), 8);
  TrainOptions o = TinyOptions(2, 8);
  UseTwoSyntheticDatasets(o, 1, 300);
  o.data.mixture[1].dataset.params = {"scenes=1", "frames=8", "width=64", "height=36", "seed=300"};
  o.data.mixture.resize(3);
  o.data.mixture[2].dataset.name = "tartanair";
  o.data.mixture[2].dataset.root = Path("tartanair");
  o.data.shape = "native";
  o.data.long_side = 56;
  o.data.strides = {1};
  o.checkpoint.every = 100;
  const TrainerResult r = Run(o, "run");
  ASSERT_EQ(r.steps_done, 8);
  const std::map<std::size_t, std::string> expected = {{0, "56x42"}, {1, "56x28"}, {2, "56x42"}};
  std::set<std::string> shapes;
  for (const MicroBatchRecord& mb : r.micro_batches) {
    shapes.insert(mb.shape);
    for (const std::size_t component : mb.components) {
      EXPECT_EQ(mb.shape, expected.at(component))
          << "a clip of mixture entry " << component << " in a " << mb.shape << " batch";
    }
  }
  EXPECT_EQ(shapes, (std::set<std::string>{"56x28", "56x42"}));
  // The log names the shapes of every step.
  std::set<std::string> logged;
  std::ifstream log(Path("run/metrics.jsonl"));
  for (std::string line; std::getline(log, line);) {
    const nlohmann::json record = nlohmann::json::parse(line);
    for (const auto& shape : record.at("shapes")) logged.insert(shape.get<std::string>());
  }
  EXPECT_EQ(logged, shapes);
  for (double loss : r.step_losses) EXPECT_TRUE(std::isfinite(loss));
}

// data.views_per_batch packs clips of the drawn view count (4-8 here) up to the budget: no batch
// holds more than 24 views, and the mean is at least 18 (a budget of 24 fits 6x4, 4x5, 4x6, 3x7 or
// 3x8 views; only an epoch's last batches are smaller).
TEST_F(TrainerTest, ViewBudgetPacksClipsUpToIt) {
  TrainOptions o = TinyOptions(2, 10);
  o.data.dataset.params = {"scenes=12", "frames=32", "width=56", "height=42"};
  o.data.views_min = 4;
  o.data.views_max = 8;
  o.data.views_max_late = 8;
  o.data.strides = {1};
  o.data.views_per_batch = 24;
  o.data.cache_views = true;
  o.loss.depth_weight = 0.0;
  o.checkpoint.every = 100;
  const TrainerResult r = Run(o, "run");
  ASSERT_EQ(r.step_views.size(), 10u);
  std::vector<int64_t> logged;
  std::ifstream log(Path("run/metrics.jsonl"));
  for (std::string line; std::getline(log, line);)
    logged.push_back(nlohmann::json::parse(line).at("views").get<int64_t>());
  EXPECT_EQ(logged, r.step_views);
  double sum = 0;
  for (const int64_t views : logged) {
    EXPECT_LE(views, 24);
    sum += static_cast<double>(views);
  }
  EXPECT_GE(sum / logged.size(), 18.0);
  std::set<int64_t> clip_counts;
  for (const MicroBatchRecord& mb : r.micro_batches) clip_counts.insert(mb.clips);
  EXPECT_GT(clip_counts.size(), 1u) << "the batch size did not follow the view count";
}

// Without a view budget a batch is clips_per_batch clips of one view count, and the counts spread
// over [views_min, views_max]: 16 steps of 8 clips of 2-8 views see at least five counts and a mean
// above 3.5 views per clip (uniform would be 5). Once a drawn count was cut to the batch's shortest
// clip, and among 8 clips one is nearly always a short tail, so such a run trained on 2-view clips.
TEST_F(TrainerTest, ClipCountBatchesSpreadTheirViewCounts) {
  TrainOptions o = TinyOptions(2, 16);
  o.data.dataset.params = {"scenes=48", "frames=24", "width=56", "height=42"};
  o.data.clips_per_batch = 8;
  o.data.views_min = 2;
  o.data.views_max = 8;
  o.data.views_max_late = 8;
  o.data.strides = {1, 2, 3};
  o.data.cache_views = true;
  o.loss.depth_weight = 0.0;
  o.checkpoint.every = 100;
  const TrainerResult r = Run(o, "run");
  ASSERT_EQ(r.micro_batches.size(), 16u);
  std::set<int64_t> per_clip;
  double sum = 0;
  int full = 0;
  for (const MicroBatchRecord& mb : r.micro_batches) {
    EXPECT_LE(mb.clips, 8);
    full += mb.clips == 8;  // an epoch's last batches may hold fewer
    per_clip.insert(mb.views);
    sum += static_cast<double>(mb.views);
  }
  EXPECT_GE(full, 8);
  EXPECT_GE(per_clip.size(), 5u);
  EXPECT_GT(sum / r.micro_batches.size(), 3.5);
}

// ---------------------------------------------------------------- memory estimate (rrr train --dry-run)

// The fitted activation model, built from probe micro-batches of up to 24 views of 2-9 patches,
// extrapolates to real micro-batches (2 clips x 6 views at 56x42; 3 x 8 at 112x84, 5x the largest
// probe's tokens per view) within 20% of the directly measured bytes, with and without gradient
// checkpointing and under bf16 autocast (measured: 1.08, 1.14, 1.06 and 0.99 of the real bytes).
TEST_F(TrainerTest, MemoryEstimateExtrapolatesTheProbesToTheRealMicroBatch) {
  TrainOptions o = TinyOptions(2, 1);
  struct Case {
    int views, budget, width, height;
    bool checkpointing;
    const char* precision;
  };
  for (const Case& c : {Case{6, 12, 56, 42, false, "fp32"}, Case{6, 12, 56, 42, true, "fp32"},
                        Case{6, 12, 56, 42, false, "bf16"}, Case{8, 24, 112, 84, false, "fp32"}}) {
    o.data.views_min = o.data.views_max = o.data.views_max_late = c.views;
    o.data.views_per_batch = c.budget;
    o.data.image_width = c.width;
    o.data.image_height = c.height;
    o.gradient_checkpointing = c.checkpointing;
    o.precision = std::string(c.precision) == "bf16" ? TrainPrecision::kBf16 : TrainPrecision::kFp32;
    const TrainingMemoryEstimate e = EstimateTrainingMemory(o);
    EXPECT_EQ(e.clips, c.budget / c.views);
    EXPECT_EQ(e.views, c.views);
    EXPECT_EQ(e.shape, (ViewShape{c.width, c.height}));
    const double measured = MeasureTrainingActivations(o, e.clips, c.views, ViewShape{c.width, c.height});
    const std::string what = std::to_string(e.clips) + "x" + std::to_string(c.views) + " at " + e.shape.ToString() +
                             ", checkpointing " + std::to_string(c.checkpointing) + ", " + c.precision;
    EXPECT_NEAR(e.activations, measured, 0.20 * measured)
        << what << ": estimated " << e.activations / 1e6 << " MB, measured " << measured / 1e6 << " MB";
    RecordProperty(what, std::to_string(e.activations / measured));
    EXPECT_GT(e.trainable_parameters, 0);
    EXPECT_LT(e.trainable_parameters, e.total_parameters);
    EXPECT_DOUBLE_EQ(e.optimizer, 2 * e.gradients);
  }
}

// Worker: the mixture run of the two-process test; writes final.safetensors to RRR_TEST_OUT.
TEST(DISABLED_TrainerWorker, MixtureRun) {
  const char* out = std::getenv("RRR_TEST_OUT");
  const char* budget = std::getenv("RRR_TEST_VIEWS_PER_BATCH");
  ASSERT_TRUE(out != nullptr && budget != nullptr);
  TrainOptions o;
  o.stage = 2;
  o.steps = 4;
  o.seed = 5;
  o.threads = 1;
  o.model.config = ParityCase("r3_tiny_a/model.json");
  o.model.init_checkpoint = ParityCase("r3_tiny_a/weights.safetensors");
  o.model.trainable = {"^backbone\\.pretrained\\.blocks\\.", "^cam_dec\\."};
  o.data.mixture.resize(2);
  o.data.mixture[0].dataset.name = o.data.mixture[1].dataset.name = "synthetic";
  o.data.mixture[0].dataset.params = {"scenes=2", "frames=8", "width=56", "height=42"};
  o.data.mixture[1].dataset.params = {"scenes=2", "frames=8", "width=64", "height=36", "seed=300"};
  o.data.shape = "native";
  o.data.long_side = 56;
  o.data.views_min = o.data.views_max = o.data.views_max_late = 4;
  o.data.strides = {1};
  o.data.views_per_batch = std::atoi(budget);
  o.optimizer.weight_decay = 0.0;
  o.optimizer.schedule.kind = LrScheduleKind::kConstant;
  o.optimizer.schedule.base_lr = 1e-2;
  o.optimizer.epsilon = 1.0;
  o.optimizer.schedule.total_steps = 4;
  o.checkpoint.every = 100;
  o.log.progress = false;
  TrainerControls c;
  c.out_dir = out;
  RunTraining(o, c);
}

// Two Gloo ranks with a budget of 8 views each (2 clips of 4 views) equal one process with a budget
// of 16 (4 clips): the same global batches, split into disjoint shards, averaged. The workers use
// AdamW epsilon 1: with 1e-8, Adam's g / sqrt(v) turns the float rounding of near-zero gradients
// (summed in another order on two ranks) into steps as large as real ones (4e-5 apart here).
TEST_F(TrainerTest, TwoGlooRanksOnTheMixtureEqualOneProcessWithTheSameGlobalBatch) {
  const int port = testing::FreePort();
  std::vector<pid_t> ranks;
  for (int rank = 0; rank < 2; ++rank) {
    ranks.push_back(testing::LaunchWorker("DISABLED_TrainerWorker.MixtureRun", {{"RANK", std::to_string(rank)},
                                                                                {"WORLD_SIZE", "2"},
                                                                                {"LOCAL_RANK", std::to_string(rank)},
                                                                                {"MASTER_ADDR", "127.0.0.1"},
                                                                                {"MASTER_PORT", std::to_string(port)},
                                                                                {"RRR_TEST_OUT", Path("two")},
                                                                                {"RRR_TEST_VIEWS_PER_BATCH", "8"}}));
  }
  const pid_t single = testing::LaunchWorker(
      "DISABLED_TrainerWorker.MixtureRun",
      {{"RANK", "0"}, {"WORLD_SIZE", "1"}, {"RRR_TEST_OUT", Path("one")}, {"RRR_TEST_VIEWS_PER_BATCH", "16"}});
  for (pid_t pid : ranks) EXPECT_EQ(testing::WaitExit(pid), 0);
  EXPECT_EQ(testing::WaitExit(single), 0);
  const SafetensorsReader one(Path("one/final.safetensors")), two(Path("two/final.safetensors"));
  const SafetensorsReader initial(ParityCase("r3_tiny_a/weights.safetensors"));
  double max_diff = 0, max_moved = 0;
  for (const auto& info : one.tensors()) {
    const torch::Tensor a = LoadTensorF32(one, info.name), b = LoadTensorF32(two, info.name);
    max_diff = std::max(max_diff, (a - b).abs().max().item<double>());
    if (const SafetensorsTensorInfo* start = initial.Find(info.name)) {
      max_moved = std::max(max_moved, (a - LoadTensorF32(initial, start->name)).abs().max().item<double>());
    }
  }
  EXPECT_LT(max_diff, 1e-5);
  EXPECT_GT(max_moved, 1e-3) << max_moved;  // training moved the weights
  RecordProperty("max_diff", std::to_string(max_diff));
}

}  // namespace
}  // namespace rrr
