// Tests of eval/depth_metrics: the numpy reference values of tests/data/depth_eval (both
// alignment modes, 1e-9 relative), ideal and analytic cases, the scale-shift fit, resizing,
// multi-sequence weighting and bad input.
#include "eval/depth_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <random>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npy.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

const std::string kDataDir = std::string(RRR_TEST_DATA_DIR) + "/depth_eval";

using testing::TempDir;

void ExpectRelativeNear(double actual, double expected, double tolerance, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), tolerance * std::abs(expected))
      << what << ": " << std::setprecision(17) << actual << " vs reference " << expected;
}

TEST(DepthMetrics, ReproducesNumpyReferenceBothModes) {
  const nlohmann::json reference = nlohmann::json::parse(ReadFileToString(kDataDir + "/reference.json"));
  for (const std::string mode : {"median", "scale"}) {
    DepthEvalOptions options;
    SetOption(VisitOf(options), "align", mode);
    options.max_depth = 70.0;
    options.clip_pred = 70.0;
    const DepthEvaluation evaluation = EvaluateDepthFolders(kDataDir + "/pred", kDataDir + "/gt", options);
    const nlohmann::json& ref = reference["modes"][mode];
    ASSERT_EQ(evaluation.sequences.size(), 1u);
    const DepthMetrics& m = evaluation.average;
    EXPECT_EQ(m.num_valid, ref["num_valid"].get<int64_t>()) << mode;
    ExpectRelativeNear(m.scale, ref["scale"].get<double>(), 1e-9, mode + " scale");
    ExpectRelativeNear(m.abs_rel, ref["abs_rel"].get<double>(), 1e-9, mode + " abs_rel");
    ExpectRelativeNear(m.delta_1_25, ref["delta_1_25"].get<double>(), 1e-9, mode + " delta_1_25");
    // The JSON the command prints carries the same values.
    const nlohmann::json out = nlohmann::json::parse(DepthEvaluationToJson(evaluation));
    EXPECT_EQ(out["abs_rel"].get<double>(), m.abs_rel);
    EXPECT_EQ(out["num_valid"].get<int64_t>(), m.num_valid);
    EXPECT_EQ(out["scale"].get<double>(), m.scale);
  }
}

DepthMap MakeMap(int h, int w, const std::vector<double>& values) {
  DepthMap m;
  m.height = h;
  m.width = w;
  m.values = values;
  return m;
}

TEST(DepthMetrics, IdenticalPredictionScoresIdealInEveryMode) {
  const DepthMap gt = MakeMap(2, 3, {1.0, 2.0, 3.0, 4.5, 0.0, 80.0});
  for (const std::string mode : {"none", "median", "scale", "scale-shift"}) {
    DepthEvalOptions options;
    SetOption(VisitOf(options), "align", mode);
    options.max_depth = 70.0;
    const DepthMetrics m = EvaluateDepthSequence({gt}, {gt}, options);
    EXPECT_EQ(m.num_valid, 4) << mode;  // 0 and 80 (>= 70) are invalid
    EXPECT_NEAR(m.abs_rel, 0.0, mode == "scale-shift" ? 1e-3 : 1e-7) << mode;
    EXPECT_EQ(m.delta_1_25, 1.0) << mode;
    EXPECT_EQ(m.delta_1_25_3, 1.0) << mode;
  }
}

TEST(DepthMetrics, KnownPerturbationMatchesAnalyticValues) {
  // pred = 1.1 gt with no alignment: |p - g| / g = 0.1 everywhere, Sq Rel = 0.01 mean(g),
  // RMSE = 0.1 sqrt(mean g^2), log RMSE = log 1.1, ratio 1.1 < 1.25: delta 1.
  const std::vector<double> g = {1.0, 2.0, 4.0, 8.0};
  std::vector<double> p;
  for (double v : g) p.push_back(1.1 * v);
  DepthEvalOptions options;
  options.align = DepthAlignment::kNone;
  DepthMetrics m = EvaluateDepthSequence({MakeMap(1, 4, p)}, {MakeMap(1, 4, g)}, options);
  EXPECT_NEAR(m.abs_rel, 0.1, 1e-15);
  EXPECT_NEAR(m.sq_rel, 0.01 * 15.0 / 4.0, 1e-15);
  EXPECT_NEAR(m.rmse, 0.1 * std::sqrt(85.0 / 4.0), 1e-14);
  EXPECT_NEAR(m.log_rmse, std::log(1.1), 1e-15);
  EXPECT_EQ(m.delta_1_25, 1.0);
  EXPECT_EQ(m.scale, 1.0);
  // pred = 1.3 gt: ratio 1.3 fails < 1.25 but passes < 1.5625.
  for (size_t i = 0; i < g.size(); ++i) p[i] = 1.3 * g[i];
  m = EvaluateDepthSequence({MakeMap(1, 4, p)}, {MakeMap(1, 4, g)}, options);
  EXPECT_NEAR(m.abs_rel, 0.3, 1e-15);
  EXPECT_EQ(m.delta_1_25, 0.0);
  EXPECT_EQ(m.delta_1_25_2, 1.0);
  // Median alignment removes a global scale exactly; the lower middle of 4 values is the 2nd.
  options.align = DepthAlignment::kMedian;
  m = EvaluateDepthSequence({MakeMap(1, 4, p)}, {MakeMap(1, 4, g)}, options);
  EXPECT_NEAR(m.scale, 2.0 / 2.6, 1e-15);
  EXPECT_NEAR(m.abs_rel, 0.0, 1e-15);
  // Post-alignment clip: values above the cap are clamped (8 * 1.3 -> 5 against gt 8).
  options.align = DepthAlignment::kNone;
  options.clip_pred = 5.0;
  m = EvaluateDepthSequence({MakeMap(1, 4, p)}, {MakeMap(1, 4, g)}, options);
  EXPECT_NEAR(m.abs_rel, (0.3 * 2 + 0.25 + 3.0 / 8.0) / 4.0, 1e-15);
}

TEST(DepthMetrics, LowerMedianTakesLowerMiddle) {
  std::vector<double> v = {4.0, 1.0, 3.0, 2.0};
  EXPECT_EQ(LowerMedian(v), 2.0);
  v = {5.0, 1.0, 3.0};
  EXPECT_EQ(LowerMedian(v), 3.0);
}

TEST(DepthMetrics, ScaleShiftRecoversAffineOffsetAndStopsEarly) {
  // gt = 2 p + 0.5 with an L1 loss; Adam from the median ratio moves towards (2, 0.5).
  std::vector<double> p, g;
  for (int i = 0; i < 200; ++i) {
    p.push_back(1.0 + 0.01 * i);
    g.push_back(2.0 * p.back() + 0.5);
  }
  DepthEvalOptions options;
  options.align = DepthAlignment::kScaleShift;
  options.adam_lr = 1e-2;  // a larger step than CUT3R's so that 1000 steps get there
  const DepthMetrics m = EvaluateDepthSequence({MakeMap(1, 200, p)}, {MakeMap(1, 200, g)}, options);
  EXPECT_NEAR(m.scale, 2.0, 0.02);
  EXPECT_NEAR(m.shift, 0.5, 0.03);
  EXPECT_LT(m.abs_rel, 5e-3);
  // One Adam step from the median init: s moves by exactly lr against the sign of the gradient
  // (Adam's first step is lr * g / |g|), t likewise.
  options.adam_lr = 1e-4;
  options.adam_max_iterations = 1;
  const DepthMetrics one = EvaluateDepthSequence({MakeMap(1, 200, p)}, {MakeMap(1, 200, g)}, options);
  std::vector<double> gs = g, ps = p;
  const double s0 = LowerMedian(gs) / LowerMedian(ps);
  double grad_s = 0.0, grad_t = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double r = s0 * p[i] - g[i];
    const double sign = r > 0 ? 1.0 : (r < 0 ? -1.0 : 0.0);
    grad_s += sign * p[i];
    grad_t += sign;
  }
  const double expected_s = s0 - 1e-4 * grad_s / (std::abs(grad_s) + 1e-8);
  const double expected_t = -1e-4 * grad_t / (std::abs(grad_t) + 1e-8);
  EXPECT_NEAR(one.scale, expected_s, 1e-12);
  EXPECT_NEAR(one.shift, expected_t, 1e-12);
  EXPECT_EQ(one.adam_iterations, 1);
}

TEST(DepthMetrics, MultiSequenceAverageIsPixelWeighted) {
  TempDir dir;
  // seq_a: 2 valid pixels with abs_rel 0.1; seq_b: 6 valid pixels with abs_rel 0.5.
  const float ga[2] = {1.f, 2.f}, pa[2] = {1.1f, 2.2f};
  const float gb[6] = {1, 1, 1, 1, 1, 1}, pb[6] = {1.5f, 1.5f, 1.5f, 1.5f, 1.5f, 1.5f};
  for (const char* side : {"pred", "gt"}) {
    fs::create_directories(dir.path() / side / "seq_a");
    fs::create_directories(dir.path() / side / "seq_b");
  }
  WriteNpy((dir.path() / "gt/seq_a/000000.npy").string(), MakeNpyFloat32({1, 2}, ga));
  WriteNpy((dir.path() / "pred/seq_a/000000.npy").string(), MakeNpyFloat32({1, 2}, pa));
  WriteNpy((dir.path() / "gt/seq_b/000000.npy").string(), MakeNpyFloat32({2, 3}, gb));
  WriteNpy((dir.path() / "pred/seq_b/000000.npy").string(), MakeNpyFloat32({2, 3}, pb));
  DepthEvalOptions options;
  options.align = DepthAlignment::kNone;
  const DepthEvaluation e = EvaluateDepthFolders((dir.path() / "pred").string(), (dir.path() / "gt").string(), options);
  ASSERT_EQ(e.sequences.size(), 2u);
  EXPECT_EQ(e.sequences[0].name, "seq_a");
  EXPECT_NEAR(e.sequences[0].abs_rel, 0.1, 1e-6);
  EXPECT_NEAR(e.sequences[1].abs_rel, 0.5, 1e-7);
  EXPECT_EQ(e.average.num_valid, 8);
  EXPECT_NEAR(e.average.abs_rel, (2 * e.sequences[0].abs_rel + 6 * e.sequences[1].abs_rel) / 8.0, 1e-15);
}

TEST(DepthMetrics, ResizesPredictionBicubicallyToGtSize) {
  TempDir dir;
  fs::create_directories(dir.path() / "pred");
  fs::create_directories(dir.path() / "gt");
  // A constant prediction stays constant under bicubic resizing (the kernel weights sum to 1).
  std::vector<float> pred(4 * 6, 3.0f), gt(8 * 12, 3.0f);
  WriteNpy((dir.path() / "pred/000000.npy").string(), MakeNpyFloat32({4, 6}, pred.data()));
  WriteNpy((dir.path() / "gt/000000.npy").string(), MakeNpyFloat32({8, 12}, gt.data()));
  DepthEvalOptions options;
  options.align = DepthAlignment::kNone;
  const DepthEvaluation e = EvaluateDepthFolders((dir.path() / "pred").string(), (dir.path() / "gt").string(), options);
  EXPECT_EQ(e.average.num_valid, 96);
  EXPECT_NEAR(e.average.abs_rel, 0.0, 1e-6);
}

TEST(DepthMetrics, RejectsBadInput) {
  TempDir dir;
  fs::create_directories(dir.path() / "pred");
  fs::create_directories(dir.path() / "gt");
  const float g[2] = {1.f, 2.f};
  const float nan_pred[2] = {1.f, std::nanf("")};
  WriteNpy((dir.path() / "gt/000000.npy").string(), MakeNpyFloat32({1, 2}, g));
  const std::string pred = (dir.path() / "pred").string(), gtd = (dir.path() / "gt").string();
  DepthEvalOptions options;
  EXPECT_THROW(EvaluateDepthFolders(pred, gtd, options), InputError);  // missing prediction
  WriteNpy((dir.path() / "pred/000000.npy").string(), MakeNpyFloat32({1, 2}, nan_pred));
  EXPECT_THROW(EvaluateDepthFolders(pred, gtd, options), InputError);  // NaN prediction
  const float zeros[2] = {0.f, 0.f};
  WriteNpy((dir.path() / "gt/000000.npy").string(), MakeNpyFloat32({1, 2}, zeros));
  EXPECT_THROW(EvaluateDepthFolders(pred, gtd, options), InputError);  // no valid pixel
  EXPECT_THROW(SetOption(VisitOf(options), "align", "mean"), InputError);
  EXPECT_THROW(EvaluateDepthFolders(pred, (dir.path() / "nothing").string(), DepthEvalOptions()), InputError);
}

}  // namespace
}  // namespace rrr
