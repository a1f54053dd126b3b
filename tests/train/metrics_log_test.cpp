// Tests of train/metrics_log and train/plot_log: JSONL round trip, resume truncation, malformed
// lines, the progress line, and the plotted image (size and where the curve is drawn).
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "rrr/core/error.h"
#include "train/metrics_log.h"
#include "train/plot_log.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

// A file in this test program's temporary folder, which is removed when the program ends.
std::string TempPath(const std::string& name) {
  static const testing::TempDir dir("rrr_metrics");
  return dir.Sub(name);
}

MetricsRecord Record(int64_t step) {
  MetricsRecord r;
  r.step = step;
  r.learning_rate = 1e-4 * (1.0 - 0.01 * step);
  r.views_per_second = 12.5;
  r.rss_mb = 800 + step;
  r.elapsed_seconds = 2.0 * step;
  r.grad_norm = 1.0 / step;
  r.losses = {{"total", 3.0 / step}, {"rot", 1.0 / step}, {"trans", 2.0 / step}};
  return r;
}

TEST(MetricsLog, RoundTripsAndCutsBackOnResume) {
  const std::string path = TempPath("metrics.jsonl");
  {
    MetricsLog log(path, -1);
    for (int64_t s = 1; s <= 6; ++s) log.Append(Record(s));
  }
  std::vector<MetricsRecord> read = ReadMetricsLog(path);
  ASSERT_EQ(read.size(), 6u);
  EXPECT_EQ(read[2].step, 3);
  EXPECT_DOUBLE_EQ(read[2].losses.at("trans"), 2.0 / 3);
  EXPECT_DOUBLE_EQ(read[2].learning_rate, 1e-4 * 0.97);
  EXPECT_DOUBLE_EQ(read[5].rss_mb, 806);
  {
    MetricsLog resumed(path, 4);  // the checkpoint was at step 4: steps 5, 6 are redone
    resumed.Append(Record(5));
  }
  read = ReadMetricsLog(path);
  ASSERT_EQ(read.size(), 5u);
  EXPECT_EQ(read.back().step, 5);
  { MetricsLog fresh(path, -1); }
  EXPECT_TRUE(ReadMetricsLog(path).empty());
}

TEST(MetricsLog, NonFiniteValuesBecomeNullAndMalformedLinesNameTheLine) {
  const std::string path = TempPath("bad.jsonl");
  MetricsRecord r = Record(1);
  r.losses["depth"] = std::nan("");
  const std::string line = MetricsRecordToJson(r);
  EXPECT_NE(line.find("\"depth\":null"), std::string::npos) << line;
  std::ofstream(path) << line << "\n"
                      << "{\"step\": 2, \"lr\": \"fast\"}\n";
  try {
    ReadMetricsLog(path);
    FAIL() << "malformed record accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "line 2");
  }
  std::ofstream(path) << line << "\n"
                      << "not json\n";
  EXPECT_THROW(ReadMetricsLog(path), InputError);
  std::ofstream(path) << line << "\n";
  EXPECT_TRUE(std::isnan(ReadMetricsLog(path)[0].losses.at("depth")));
  // A last line without its newline was cut by a kill mid-write (or is still being written): left out,
  // so a resumed run and rrr plot-log read the complete records.
  std::ofstream(path) << line << "\n" << line.substr(0, line.size() / 2);
  EXPECT_EQ(ReadMetricsLog(path).size(), 1u);
  {
    MetricsLog resumed(path, 1);
    resumed.Append(Record(2));
  }
  ASSERT_EQ(ReadMetricsLog(path).size(), 2u);
  EXPECT_EQ(ReadMetricsLog(path)[1].step, 2);
}

TEST(MetricsLog, ProgressLineShowsStepLossesRateAndEta) {
  const std::string text = ProgressLine(Record(10), 20);
  EXPECT_EQ(text,
            "step 10/20 | loss 0.3000 (rot 0.1000 trans 0.2000) | lr 9.00e-05 | 12.5 views/s | 810 MB | eta 0m20s");
  // Resumed at step 8: the record's 20 s elapsed bought 2 steps, so the 10 left take 100 s.
  EXPECT_NE(ProgressLine(Record(10), 20, 8).find("| eta 1m40s"), std::string::npos) << ProgressLine(Record(10), 20, 8);
  EXPECT_EQ(ProgressLine(Record(10), 20, 10).find("eta"), std::string::npos);  // no step taken yet
}

TEST(PlotLog, DrawsOnePanelPerSeriesWithTheCurveInside) {
  std::vector<MetricsRecord> records;
  for (int64_t s = 1; s <= 50; ++s) records.push_back(Record(s));
  const std::string path = TempPath("curves.png");
  PlotLogOptions options;
  PlotMetricsLog(records, path, options);
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  // 3 loss panels + lr + grad norm + throughput + memory = 7 panels in 3 columns: 3 rows.
  EXPECT_EQ(image.cols, 3 * options.panel_width);
  EXPECT_EQ(image.rows, 3 * options.panel_height);
  // The first panel's smoothed curve (BGR 180, 90, 20) is drawn inside its plot area; panel 4's
  // learning rate falls linearly, so its curve starts at the top left and ends at the bottom right.
  auto has_curve_near = [&](int x, int y) {
    for (int dy = -3; dy <= 3; ++dy) {
      for (int dx = -3; dx <= 3; ++dx) {
        const cv::Vec3b p = image.at<cv::Vec3b>(y + dy, x + dx);
        if (std::abs(p[0] - 180) < 40 && std::abs(p[1] - 90) < 40 && std::abs(p[2] - 20) < 40) return true;
      }
    }
    return false;
  };
  const int panel_y = options.panel_height;  // second row holds lr at column 0
  EXPECT_TRUE(has_curve_near(70 + 1, panel_y + 28 + 1));
  EXPECT_TRUE(has_curve_near(options.panel_width - 15 - 2, panel_y + options.panel_height - 38 - 2));
  EXPECT_FALSE(has_curve_near(options.panel_width - 15 - 2, panel_y + 28 + 4));
  EXPECT_THROW(PlotMetricsLog({}, path), InputError);
  EXPECT_THROW(PlotMetricsLog(records, TempPath("curves.nothing")), InputError);
}

}  // namespace
}  // namespace rrr
