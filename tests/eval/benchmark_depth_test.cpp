// Tests of the video-depth benchmark runner (eval/benchmark_depth) on tiny native-format Sintel
// and Bonn fixtures with depth/NNNNNN.npy predictions: ideal predictions score Abs Rel 0 and
// delta 1; a 10 % over-estimate without alignment scores Abs Rel 0.1 exactly and RMSE 0.1 x the
// GT's RMS; the Sintel cap drops GT pixels >= 70; half-size predictions are resized to GT size.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "eval/benchmark_depth.h"
#include "rrr/core/error.h"
#include "tests/common/temp_dir.h"
#include "tests/eval/benchmark_test_fixtures.h"

namespace rrr {
namespace {
using namespace testing;  // NOLINT: the fixture writers

cv::Mat Constant(float v, int h = kH, int w = kW) { return cv::Mat(h, w, CV_32FC1, cv::Scalar(v)); }

TEST(DepthBenchmark, SintelIdealHalfSizePredictionsScoreIdeal) {
  TempDir tmp;
  WriteSintelSequence(tmp.Sub("data"), "alley_2", 3);  // GT depth 2.5, 3.0, 3.5
  WriteDepthPrediction(tmp.Sub("pred/alley_2"), {Constant(2.5f, kH / 2, kW / 2), Constant(3.0f, kH / 2, kW / 2),
                                                 Constant(3.5f, kH / 2, kW / 2)});
  const DepthBenchmarkResult r =
      RunDepthBenchmark("sintel_depth", DepthBenchmarkPreset("sintel_depth"), tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.evaluation.sequences.size(), 1u);
  const DepthMetrics& m = r.evaluation.average;
  EXPECT_EQ(m.num_valid, 3 * kW * kH);
  EXPECT_NEAR(m.abs_rel, 0.0, 1e-12);
  EXPECT_NEAR(m.rmse, 0.0, 1e-12);
  EXPECT_EQ(m.delta_1_25, 1.0);
  EXPECT_NEAR(m.scale, 1.0, 1e-12);
  WriteDepthBenchmarkResult(r, tmp.Sub("out"));
  std::ifstream in(tmp.Sub("out/results.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["abs_rel"].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(j["align"].get<std::string>(), "median");  // the paper's protocol
}

TEST(DepthBenchmark, SintelScaleAlignmentAndCap) {
  TempDir tmp;
  WriteSintelSequence(tmp.Sub("data"), "market_2", 2);  // GT 2.5, 3.0
  // Frame 0 GT pixel (0, 0) beyond the cap of 70: excluded from the mask.
  cv::Mat far = Constant(2.5f);
  far.at<float>(0, 0) = 80.0f;
  WriteSintelDepth(tmp.Sub("data/depth/market_2/frame_0001.dpt"), far);
  WriteDepthPrediction(tmp.Sub("pred/market_2"), {Constant(5.0f), Constant(6.0f)});  // 2 x GT, scale removes it
  const DepthBenchmarkResult r =
      RunDepthBenchmark("sintel_depth", DepthBenchmarkPreset("sintel_depth"), tmp.Sub("data"), tmp.Sub("pred"));
  const DepthMetrics& m = r.evaluation.average;
  EXPECT_EQ(m.num_valid, 2 * kW * kH - 1);
  EXPECT_NEAR(m.scale, 0.5, 1e-9);
  EXPECT_NEAR(m.abs_rel, 0.0, 1e-9);
}

TEST(DepthBenchmark, BonnSubsetAndKnownOverestimateWithoutAlignment) {
  TempDir tmp;
  WriteTumSequence(tmp.Sub("data/rgbd_bonn_balloon2"), 33, 10000);  // frames 30..32: (10000 + 100 i) / 5000 m
  std::vector<cv::Mat> pred;
  double sum_sq = 0;
  for (int f = 30; f < 33; ++f) {
    const double g = static_cast<float>((10000 + 100 * f) / 5000.0);
    pred.push_back(Constant(static_cast<float>(1.1 * g)));
    sum_sq += g * g;
  }
  WriteDepthPrediction(tmp.Sub("pred/rgbd_bonn_balloon2"), pred);
  DepthBenchmarkOptions o = DepthBenchmarkPreset("bonn_depth");
  o.depth.align = DepthAlignment::kNone;
  const DepthBenchmarkResult r = RunDepthBenchmark("bonn_depth", o, tmp.Sub("data"), tmp.Sub("pred"));
  const DepthMetrics& m = r.evaluation.average;
  EXPECT_EQ(m.num_frames, 3);
  EXPECT_EQ(m.num_valid, 3 * kW * kH);
  EXPECT_NEAR(m.abs_rel, 0.1, 1e-6);  // float32 storage of 1.1 g
  EXPECT_NEAR(m.rmse, 0.1 * std::sqrt(sum_sq / 3), 1e-6);
  EXPECT_EQ(m.delta_1_25, 1.0);
  // A missing prediction frame is an InputError naming the file.
  std::filesystem::remove(tmp.Sub("pred/rgbd_bonn_balloon2/depth/000002.npy"));
  EXPECT_THROW(RunDepthBenchmark("bonn_depth", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
}

TEST(DepthBenchmark, ConfigFilesHoldThePresets) {
  for (const std::string& name : DepthBenchmarkNames()) {
    DepthBenchmarkOptions preset = DepthBenchmarkPreset(name);
    DepthBenchmarkOptions loaded;
    LoadOptionsFile(loaded, std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/" + name + ".yaml");
    EXPECT_EQ(ToYaml(loaded), ToYaml(preset)) << name;
  }
}

}  // namespace
}  // namespace rrr
