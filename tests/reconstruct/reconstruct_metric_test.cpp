// Metric anchoring: the trimmed median ratio (analytic), metric depth folders (.npy, 16-bit PNG,
// resampling through the image's resize and crop, bad files), the back-end journal record, and
// whole `rrr reconstruct` runs of the bundled model on a rendered sequence with its exact depth as
// --metric-depth: the anchored run is the unanchored one times the first frame's scale, each
// segment after a reset takes its own anchor, and missing or empty maps leave a segment unanchored;
// and --metric-checkpoint (the parity fixture's tiny DA3-Metric) under both network_depth rules.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "data_loaders/synthetic_scene.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/image_io.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/model/mono_depth_network.h"
#include "rrr/io/trajectory_io.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/stream/backend_journal.h"
#include "rrr/reconstruct/frame_source.h"
#include "rrr/reconstruct/metric_depth.h"
#include "rrr/stream/metric_scale.h"
#include "rrr/reconstruct/reconstruct_run.h"
#include "rrr/reconstruct/reconstruction_writer.h"
#include "tests/common/expect_error.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

const std::string kData = RRR_TEST_DATA_DIR;
const std::string kModel = kData + "/../../models/r3_tiny_synthetic.safetensors";
const std::string kMetricCase = kData + "/parity/da3_metric_tiny_a";

using testing::ExpectInputErrorMentions;
using testing::TempDir;

TEST(MetricScale, FitIsTheTrimmedMedianOfTheConfidentRatios) {
  // 1000 good pixels at ratio 2.5, a few wild ones, and pixels each rule must drop.
  std::vector<float> pred, conf, metric;
  for (int k = 0; k < 1000; ++k) {
    pred.push_back(1.0f + 0.01f * k);
    conf.push_back(2.0f);
    metric.push_back(2.5f * pred.back());
  }
  for (int k = 0; k < 20; ++k) {  // outliers both ways, inside the 5 % tails
    pred.push_back(1.0f);
    conf.push_back(2.0f);
    metric.push_back(k % 2 == 0 ? 100.0f : 0.01f);
  }
  pred.push_back(1.0f), conf.push_back(1.01f), metric.push_back(50.0f);  // not confident
  pred.push_back(1.0f), conf.push_back(2.0f), metric.push_back(0.0f);    // a hole
  pred.push_back(0.0f), conf.push_back(2.0f), metric.push_back(3.0f);    // no prediction
  pred.push_back(1.0f), conf.push_back(2.0f), metric.push_back(std::nanf(""));
  MetricScaleOptions o;
  const MetricScaleFit fit = FitMetricScale({{pred.data(), conf.data(), metric.data(), pred.size()}}, o);
  ASSERT_TRUE(fit.scale.has_value()) << fit.reason;
  EXPECT_NEAR(*fit.scale, 2.5, 1e-6);
  EXPECT_EQ(fit.pixels, 1020);
  EXPECT_LT(fit.used, 1020);  // the tails went

  // Ratios 1 .. 101 in one frame: quantiles 6 and 96 (linear), median of 6 .. 96 = 51.
  pred.assign(101, 1.0f), conf.assign(101, 2.0f), metric.clear();
  for (int k = 1; k <= 101; ++k) metric.push_back(static_cast<float>(k));
  const MetricScaleFit ramp = FitMetricScale({{pred.data(), conf.data(), metric.data(), 101}}, o);
  EXPECT_EQ(ramp.used, 91);
  EXPECT_DOUBLE_EQ(*ramp.scale, 51.0);

  // Pooled over frames; too few pixels is no scale with a reason.
  o.min_pixels = 300;
  const MetricScaleFit few = FitMetricScale({{pred.data(), conf.data(), metric.data(), 101}}, o);
  EXPECT_FALSE(few.scale.has_value());
  EXPECT_NE(few.reason.find("metric.min_pixels 300"), std::string::npos) << few.reason;
  const MetricScaleFit pooled = FitMetricScale({{pred.data(), conf.data(), metric.data(), 101},
                                                {pred.data(), conf.data(), metric.data(), 101},
                                                {pred.data(), conf.data(), metric.data(), 101}},
                                               o);
  EXPECT_EQ(pooled.pixels, 303);
  EXPECT_DOUBLE_EQ(*pooled.scale, 51.0);
}

// A 4 x 2 network frame cut from an 8 x 6 original: resized by 0.5 (to 4 x 3), then 1 row cropped.
SourceFrame SmallFrame(const std::string& name, int64_t source_index) {
  SourceFrame f;
  f.index = source_index;
  f.source_index = source_index;
  f.name = name;
  f.width = 4;
  f.height = 2;
  f.scale_x = 0.5;
  f.scale_y = 0.5;
  f.crop_left = 0;
  f.crop_top = 1;
  f.original_width = 8;
  f.original_height = 6;
  return f;
}

TEST(MetricDepthFolder, ReadsNpyAndPngAndResamplesThroughTheImagesResizeAndCrop) {
  const TempDir folder_dir("rrr_metric_folder");
  const fs::path& dir = folder_dir.path();
  // Original-resolution map: value = 10 * row + column (metres).
  std::vector<float> map(48);
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 8; ++x) map[y * 8 + x] = static_cast<float>(10 * y + x);
  }
  map[0] = 0.0f;
  WriteNpy((dir / "img_a.npy").string(), MakeNpyFloat32({6, 8}, map.data()));
  const MetricDepthFolder folder(dir.string(), 0.001);
  const auto a = folder.ForFrame(SmallFrame("img_a.jpg", 0));
  ASSERT_TRUE(a.has_value());
  // Network pixel (u, v) has its centre at original ((u + 0.5) / 0.5, (v + 1.5) / 0.5) = (2u + 1, 2v + 3).
  const std::vector<float> expected = {31, 33, 35, 37, 51, 53, 55, 57};
  EXPECT_EQ(*a, expected);

  // A half-resolution 16-bit PNG in millimetres, found by the source index (video frames).
  Image16 png;
  png.width = 4;
  png.height = 3;
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) png.pixels.push_back(static_cast<uint16_t>(1000 * (10 * y + x)));
  }
  WriteImage16((dir / "000007.png").string(), png);
  const auto b = folder.ForFrame(SmallFrame("video frame 7", 7));
  ASSERT_TRUE(b.has_value());
  // Original (2u + 1, 2v + 3) is map pixel (u, v + 1).
  const std::vector<float> expected_b = {10, 11, 12, 13, 20, 21, 22, 23};
  for (int k = 0; k < 8; ++k) EXPECT_NEAR((*b)[k], expected_b[k], 1e-5);

  // No file: none. Another aspect ratio: an error naming the file and its size.
  EXPECT_FALSE(folder.ForFrame(SmallFrame("img_b.jpg", 3)).has_value());
  std::vector<float> square(36, 1.0f);
  WriteNpy((dir / "img_c.npy").string(), MakeNpyFloat32({6, 6}, square.data()));
  ExpectInputErrorMentions([&] { folder.ForFrame(SmallFrame("img_c.jpg", 4)); }, {"img_c.npy", "6 x 6", "8 x 6"},
                           "a 6 x 6 map of an 8 x 6 image");
  WriteNpy((dir / "img_d.npy").string(), MakeNpyFloat32({2, 6, 8}, std::vector<float>(96, 1.0f).data()));
  EXPECT_THROW(folder.ForFrame(SmallFrame("img_d.jpg", 5)), InputError);
  EXPECT_THROW(MetricDepthFolder((dir / "absent").string(), 0.001), InputError);
  EXPECT_THROW(MetricDepthFolder(dir.string(), 0.0), InputError);
}

TEST(MetricScale, AnchorRecordsRoundTripThroughTheBackendJournal) {
  BackendCall anchor;
  anchor.kind = BackendCall::Kind::kAnchorScale;
  anchor.anchor_scale = 2.75;
  const std::vector<BackendCall> calls = ParseBackendJournal(EncodeBackendCall(anchor), "journal");
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0].kind, BackendCall::Kind::kAnchorScale);
  EXPECT_EQ(calls[0].anchor_scale, 2.75);
  anchor.anchor_scale = -1.0;
  EXPECT_THROW(ParseBackendJournal(EncodeBackendCall(anchor), "journal"), InputError);
  StreamBackend backend(StreamPreset("paper"));
  EXPECT_THROW(backend.AnchorScale(0.0), InputError);
  backend.AnchorScale(3.0);
  EXPECT_EQ(backend.scale_factor(), 3.0);
}

// The rendered sequence (exact depth in metres) shared by the reconstruction tests.
class ReconstructMetric : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sequence_dir_ = new TempDir("rrr_metric_sequence");
    sequence_ = &sequence_dir_->path();
    SyntheticSceneOptions scene;
    scene.frames = 40;
    scene.seed = 1000;
    WriteSyntheticSequence(scene, sequence_->string());
  }
  static void TearDownTestSuite() { delete sequence_dir_; }

  static ReconstructRunReport Run(const fs::path& out, const std::string& metric_dir,
                                  std::vector<std::string> sets = {}, const std::string& metric_checkpoint = "") {
    ReconstructRunOptions o;
    if (!metric_checkpoint.empty()) {
      o.reconstructor.metric_checkpoint = metric_checkpoint;
      o.reconstructor.metric_model_config = kMetricCase + "/model.json";
    }
    o.input = (*sequence_ / "color").string();
    o.checkpoint = kModel;
    o.out_dir = out.string();
    o.input_options.size = 0;
    o.reconstructor.metric_depth = metric_dir;
    sets.push_back("output.progress=false");
    sets.push_back("output.colmap=false");
    sets.push_back("output.glb=false");
    sets.push_back("output.pictures=false");
    ResolveReconstructOptions(o, sets);
    return RunReconstruction(o);
  }

  // A copy of the ground-truth depth folder, frame k's map times factor(k).
  static std::unique_ptr<TempDir> ScaledDepth(const std::string& tag, const std::function<double(int)>& factor) {
    auto folder = std::make_unique<TempDir>("rrr_metric_" + tag);
    const fs::path& dir = folder->path();
    for (int k = 0; k < 40; ++k) {
      const std::string name = OutputIndexName(k) + ".npy";
      std::vector<float> d = ReadNpy((*sequence_ / "depth" / name).string()).ToFloat32();
      for (float& v : d) v = static_cast<float>(v * factor(k));
      const NpyArray original = ReadNpy((*sequence_ / "depth" / name).string());
      WriteNpy((dir / name).string(), MakeNpyFloat32(original.shape, d.data()));
    }
    return folder;
  }

  static nlohmann::json Keyframes(const fs::path& out) {
    return nlohmann::json::parse(ReadFileToString((out / "keyframes.json").string()));
  }

  static TempDir* sequence_dir_;
  static const fs::path* sequence_;
};
TempDir* ReconstructMetric::sequence_dir_ = nullptr;
const fs::path* ReconstructMetric::sequence_ = nullptr;

TEST_F(ReconstructMetric, AnchoredRunIsTheUnanchoredRunTimesTheFirstFramesScale) {
  const TempDir plain_dir("rrr_metric_plain"), metric_dir("rrr_metric_anchored");
  const fs::path &plain = plain_dir.path(), &metric = metric_dir.path();
  Run(plain, "");
  const ReconstructRunReport report = Run(metric, (*sequence_ / "depth").string());
  EXPECT_EQ(report.units, "metres");
  const nlohmann::json kf = Keyframes(metric);
  EXPECT_EQ(kf.at("units"), "metres");
  ASSERT_EQ(kf.at("segments").size(), 1u);
  const double s = kf.at("segments")[0].at("scale").get<double>();
  EXPECT_EQ(kf.at("segments")[0].at("units"), "metres");
  EXPECT_EQ(Keyframes(plain).at("units"), "model");
  EXPECT_EQ(Keyframes(plain).at("segments")[0].at("scale").get<double>(), 1.0);

  // The scale is the fit of frame 0's raw depth (the unanchored run's) to its metric map.
  const std::vector<float> raw = ReadNpy((plain / "depth" / "000000.npy").string()).ToFloat32();
  const std::vector<float> conf = ReadNpy((plain / "conf" / "000000.npy").string()).ToFloat32();
  const NpyArray shape = ReadNpy((plain / "depth" / "000000.npy").string());
  SourceFrame f;
  f.name = "000000.png";
  f.height = static_cast<int>(shape.shape[0]);
  f.width = static_cast<int>(shape.shape[1]);
  f.original_width = 160;
  f.original_height = 120;
  f.scale_x = static_cast<double>(f.width) / 160;  // 160 x 120 -> the model's 4:3 input size, no crop
  f.scale_y = static_cast<double>(f.height) / 120;
  const std::vector<float> gt = *MetricDepthFolder((*sequence_ / "depth").string(), 0.001).ForFrame(f);
  const MetricScaleFit fit = FitMetricScale({{raw.data(), conf.data(), gt.data(), raw.size()}}, MetricScaleOptions());
  ASSERT_TRUE(fit.scale.has_value());
  EXPECT_NEAR(s, *fit.scale, 1e-6 * s);
  bool event = false;
  for (const auto& e : kf.at("events")) {
    if (e.at("type") == "metric_anchor") {
      event = true;
      EXPECT_EQ(e.at("frames"), nlohmann::json::array({0}));
      EXPECT_NEAR(e.at("scale").get<double>(), s, 1e-9 * s);
    }
  }
  EXPECT_TRUE(event);

  // Every camera centre and depth is the unanchored one times s.
  const Trajectory a = ReadTumTrajectory((plain / "trajectory.tum").string());
  const Trajectory b = ReadTumTrajectory((metric / "trajectory.tum").string());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LT((b.world_from_cam[k].translation() - s * a.world_from_cam[k].translation()).norm(),
              1e-5 * (1.0 + s * a.world_from_cam[k].translation().norm()))
        << "frame " << k;
    EXPECT_LT((b.world_from_cam[k].rotation() - a.world_from_cam[k].rotation()).norm(), 1e-6);
  }
  const std::vector<float> anchored = ReadNpy((metric / "depth" / "000010.npy").string()).ToFloat32();
  const std::vector<float> raw10 = ReadNpy((plain / "depth" / "000010.npy").string()).ToFloat32();
  for (std::size_t k = 0; k < anchored.size(); k += 97) EXPECT_NEAR(anchored[k], s * raw10[k], 1e-5 * anchored[k]);
  // Frame 0's anchored depth is metric: the median ratio to the truth over its confident pixels is 1.
  const std::vector<float> d0 = ReadNpy((metric / "depth" / "000000.npy").string()).ToFloat32();
  EXPECT_NEAR(*FitMetricScale({{d0.data(), conf.data(), gt.data(), d0.size()}}, MetricScaleOptions()).scale, 1.0, 1e-5);

  std::ifstream stats(metric / "run_stats.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(stats, line));
  EXPECT_EQ(nlohmann::json::parse(line).at("units"), "metres");
}

TEST_F(ReconstructMetric, EachSegmentTakesItsOwnAnchorAtItsReset) {
  // Frame 0's map is the truth, every later one twice the truth: segment 0 (anchored on frame 0)
  // keeps its scale, and every later segment (anchored on its bridge) doubles its scale.
  const fs::path truth = (*sequence_ / "depth");
  const auto doubled_dir = ScaledDepth("doubled", [](int k) { return k == 0 ? 1.0 : 2.0; });
  const fs::path& doubled = doubled_dir->path();
  for (const std::string& mode : {std::string("bridge"), std::string("depth_ransac")}) {
    for (const std::string& pool : {std::string("first"), std::string("bridge")}) {
      SCOPED_TRACE(mode + " / pool " + pool);
      const std::vector<std::string> sets = {"stream.segment.max_segment_frames=15", "stream.segment.scale=" + mode,
                                             "stream.metric.pool=" + pool};
      const TempDir a_dir("rrr_metric_truth"), b_dir("rrr_metric_doubled_run");
      const fs::path &a = a_dir.path(), &b = b_dir.path();
      Run(a, truth.string(), sets);
      Run(b, doubled.string(), sets);
      const nlohmann::json sa = Keyframes(a).at("segments"), sb = Keyframes(b).at("segments");
      ASSERT_GE(sa.size(), 3u);
      ASSERT_EQ(sa.size(), sb.size());
      EXPECT_NEAR(sb[0].at("scale").get<double>(), sa[0].at("scale").get<double>(), 1e-9);
      for (std::size_t k = 1; k < sa.size(); ++k) {
        EXPECT_NEAR(sb[k].at("scale").get<double>(), 2.0 * sa[k].at("scale").get<double>(),
                    1e-5 * sa[k].at("scale").get<double>())
            << "segment " << k;
        EXPECT_EQ(sb[k].at("units"), "metres");
      }
      int anchors = 0;
      const nlohmann::json events = Keyframes(a).at("events");
      for (const auto& e : events) {
        if (e.at("type") != "metric_anchor") continue;
        ++anchors;
        EXPECT_EQ(e.at("frames").size(), anchors == 1 || pool == "first" ? 1u : 5u) << e.dump();
      }
      EXPECT_EQ(anchors, static_cast<int>(sa.size()));
    }
  }
}

TEST_F(ReconstructMetric, MissingOrEmptyMapsLeaveTheSegmentUnanchoredAndBadOnesAreErrors) {
  // Frame 0 has no map: the first segment stays in model units; the later ones are anchored.
  const auto gaps_dir = ScaledDepth("gaps", [](int) { return 1.0; });
  const fs::path& gaps = gaps_dir->path();
  fs::remove(gaps / "000000.npy");
  const TempDir out_dir("rrr_metric_gaps_run");
  const fs::path& out = out_dir.path();
  ReconstructRunReport report = Run(out, gaps.string(), {"stream.segment.max_segment_frames=15"});
  EXPECT_EQ(report.units, "mixed");
  nlohmann::json kf = Keyframes(out);
  EXPECT_EQ(kf.at("segments")[0].at("units"), "model");
  EXPECT_EQ(kf.at("segments")[1].at("units"), "metres");
  const nlohmann::json& first = kf.at("events")[0];
  ASSERT_EQ(first.at("type"), "metric_anchor") << first.dump();
  EXPECT_TRUE(first.at("scale").is_null());
  EXPECT_NE(first.at("reason").get<std::string>().find("no metric depth map"), std::string::npos) << first.dump();

  // An all-invalid map (zeros): unanchored, the reason counts the pixels.
  std::vector<float> zeros(120 * 160, 0.0f);
  WriteNpy((gaps / "000000.npy").string(), MakeNpyFloat32({120, 160}, zeros.data()));
  report = Run(out, gaps.string());
  EXPECT_EQ(report.units, "model");
  kf = Keyframes(out);
  EXPECT_NE(kf.at("events")[0].at("reason").get<std::string>().find("0 pixels"), std::string::npos);

  // A map of another shape is an error naming it.
  std::vector<float> wrong(100 * 100, 1.0f);
  WriteNpy((gaps / "000000.npy").string(), MakeNpyFloat32({100, 100}, wrong.data()));
  ExpectInputErrorMentions([&] { Run(out, gaps.string()); }, {"000000.npy"}, "a 100 x 100 map");
}

TEST_F(ReconstructMetric, FullContextModeIsAnchoredOnItsFirstFrame) {
  const TempDir plain_dir("rrr_metric_full_plain"), metric_dir("rrr_metric_full_metric");
  const fs::path &plain = plain_dir.path(), &metric = metric_dir.path();
  Run(plain, "", {"mode=full", "input.max_frames=12"});
  Run(metric, (*sequence_ / "depth").string(), {"mode=full", "input.max_frames=12"});
  const double s = Keyframes(metric).at("segments")[0].at("scale").get<double>();
  EXPECT_EQ(Keyframes(metric).at("units"), "metres");
  const Trajectory a = ReadTumTrajectory((plain / "trajectory.tum").string());
  const Trajectory b = ReadTumTrajectory((metric / "trajectory.tum").string());
  ASSERT_EQ(a.size(), 12u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LT((b.world_from_cam[k].translation() - s * a.world_from_cam[k].translation()).norm(),
              1e-5 * (1.0 + s * a.world_from_cam[k].translation().norm()));
  }
  // Edge alignment is a streaming step: asked for in full-context mode it is an error, not ignored.
  const TempDir aligned_dir("rrr_metric_full_aligned");
  EXPECT_THROW(Run(aligned_dir.path(), (*sequence_ / "depth").string(),
                   {"mode=full", "input.max_frames=12", "stream.metric.align_edges=true"}),
               InputError);
}

// --metric-checkpoint: the metric network runs on frame 0's network input; "raw" takes its depth as
// metres (official R^3), "focal" times f / 300 with frame 0's focal (DA3). Both scales are
// recomputed here from the unanchored run's files and an independent forward of the network.
TEST_F(ReconstructMetric, MetricNetworkAnchorsTheFirstFrameUnderBothRules) {
  const TempDir plain_dir("rrr_metric_net_plain"), focal_dir("rrr_metric_net_focal"), raw_dir("rrr_metric_net_raw");
  const fs::path &plain = plain_dir.path(), &focal = focal_dir.path(), &raw = raw_dir.path();
  const std::string weights = kMetricCase + "/weights.safetensors";
  Run(plain, "", {"input.max_frames=12"});
  const ReconstructRunReport report = Run(focal, "", {"input.max_frames=12"}, weights);
  Run(raw, "", {"input.max_frames=12", "stream.metric.network_depth=raw"}, weights);
  EXPECT_EQ(report.units, "metres");
  EXPECT_EQ(Keyframes(focal).at("units"), "metres");
  const double s_focal = Keyframes(focal).at("segments")[0].at("scale").get<double>();
  const double s_raw = Keyframes(raw).at("segments")[0].at("scale").get<double>();

  // The network's depth of frame 0, from the same preprocessing.
  // The run's input size: the bundled model's training size (its rrr_input_size).
  int trained_width = 0, trained_height = 0;
  ASSERT_TRUE(CheckpointInputSize(kModel, &trained_width, &trained_height));
  FrameSourceOptions source_options;
  source_options.size = std::max(trained_width, trained_height);
  const std::optional<SourceFrame> f0 = OpenFrameSource((*sequence_ / "color").string(), source_options)->Next();
  ASSERT_TRUE(f0.has_value());
  MonoDepthNetwork net(LoadModelConfig(kMetricCase + "/model.json"));
  LoadCheckpoint(net, weights);
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor image =
      torch::from_blob(const_cast<float*>(f0->network_input.data()), {1, 1, 3, f0->height, f0->width}, torch::kFloat32);
  const torch::Tensor metric = net->forward(image).depth.contiguous();
  const std::vector<float> metric0(metric.data_ptr<float>(), metric.data_ptr<float>() + metric.numel());
  const std::vector<float> raw0 = ReadNpy((plain / "depth" / "000000.npy").string()).ToFloat32();
  const std::vector<float> conf0 = ReadNpy((plain / "conf" / "000000.npy").string()).ToFloat32();
  ASSERT_EQ(metric0.size(), raw0.size());
  const MetricScaleFit fit =
      FitMetricScale({{raw0.data(), conf0.data(), metric0.data(), raw0.size()}}, MetricScaleOptions());
  ASSERT_TRUE(fit.scale.has_value());
  EXPECT_NEAR(s_raw, *fit.scale, 1e-5 * s_raw);
  const std::vector<float> k = ReadNpz((plain / "camera" / "000000.npz").string()).at("intrinsics").ToFloat32();
  const double f = 0.5 * (k[0] + k[4]);
  EXPECT_NEAR(s_focal, s_raw * f / 300.0, 1e-5 * s_focal);

  // The anchored trajectory is the unanchored one times the scale.
  const Trajectory a = ReadTumTrajectory((plain / "trajectory.tum").string());
  const Trajectory b = ReadTumTrajectory((focal / "trajectory.tum").string());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_LT((b.world_from_cam[j].translation() - s_focal * a.world_from_cam[j].translation()).norm(),
              1e-5 * (1.0 + s_focal * a.world_from_cam[j].translation().norm()));
  }
}

// With resets, every segment is anchored by the network on its bridge (pool bridge: all of it).
TEST_F(ReconstructMetric, MetricNetworkAnchorsEverySegment) {
  const TempDir out_dir("rrr_metric_net_resets");
  const fs::path& out = out_dir.path();
  Run(out, "", {"stream.segment.max_segment_frames=15", "stream.metric.pool=bridge"},
      kMetricCase + "/weights.safetensors");
  const nlohmann::json kf = Keyframes(out);
  EXPECT_EQ(kf.at("units"), "metres");
  ASSERT_GE(kf.at("segments").size(), 3u);
  for (const auto& segment : kf.at("segments")) EXPECT_EQ(segment.at("units"), "metres") << segment.dump();
  int anchors = 0;
  for (const auto& e : kf.at("events")) {
    if (e.at("type") != "metric_anchor") continue;
    ++anchors;
    EXPECT_EQ(e.at("frames").size(), anchors == 1 ? 1u : 5u) << e.dump();
    EXPECT_GT(e.at("scale").get<double>(), 0.0);
  }
  EXPECT_EQ(anchors, static_cast<int>(kf.at("segments").size()));
}

}  // namespace
}  // namespace rrr
