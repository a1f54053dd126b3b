// train/plot_log: see plot_log.h. Plain OpenCV drawing; no plotting library.
#include "train/plot_log.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

struct Series {
  std::string title;
  std::vector<double> steps, values;
  bool smooth = false;
};

std::string FormatTick(double v) {
  char buffer[32];
  if (v != 0 && (std::abs(v) < 1e-2 || std::abs(v) >= 1e4)) {
    std::snprintf(buffer, sizeof(buffer), "%.2e", v);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.3g", v);
  }
  return buffer;
}

void DrawPanel(cv::Mat& canvas, const cv::Rect& area, const Series& series, double smoothing) {
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200), raw(235, 190, 150), line(180, 90, 20);
  const int left = 70, right = 15, top = 28, bottom = 38;
  const cv::Rect plot(area.x + left, area.y + top, area.width - left - right, area.height - top - bottom);
  cv::putText(canvas, series.title, {area.x + left, area.y + 19}, cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1,
              cv::LINE_AA);
  std::vector<double> xs, ys;
  for (size_t k = 0; k < series.values.size(); ++k) {
    if (std::isfinite(series.values[k])) {
      xs.push_back(series.steps[k]);
      ys.push_back(series.values[k]);
    }
  }
  cv::rectangle(canvas, plot, black, 1);
  if (xs.empty()) {
    cv::putText(canvas, "no finite values", {plot.x + 10, plot.y + plot.height / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                black, 1, cv::LINE_AA);
    return;
  }
  double x0 = xs.front(), x1 = xs.back();
  double y0 = *std::min_element(ys.begin(), ys.end()), y1 = *std::max_element(ys.begin(), ys.end());
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 - y0 < 1e-12 * std::max(1.0, std::abs(y0))) {
    y0 -= 0.5 * std::max(1e-12, std::abs(y0));
    y1 += 0.5 * std::max(1e-12, std::abs(y1));
  }
  auto to_pixel = [&](double x, double y) {
    return cv::Point(plot.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * (plot.width - 1))),
                     plot.y + static_cast<int>(std::lround((y1 - y) / (y1 - y0) * (plot.height - 1))));
  };
  for (int k = 0; k <= 4; ++k) {  // horizontal grid with value labels, vertical with step labels
    const double y = y0 + (y1 - y0) * k / 4.0;
    const int py = to_pixel(x0, y).y;
    cv::line(canvas, {plot.x + 1, py}, {plot.x + plot.width - 2, py}, grey, 1);
    cv::putText(canvas, FormatTick(y), {area.x + 4, py + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.38, black, 1, cv::LINE_AA);
    const double x = x0 + (x1 - x0) * k / 4.0;
    const int px = to_pixel(x, y0).x;
    cv::line(canvas, {px, plot.y + 1}, {px, plot.y + plot.height - 2}, grey, 1);
    cv::putText(canvas, FormatTick(std::round(x)), {px - 12, plot.y + plot.height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                black, 1, cv::LINE_AA);
  }
  cv::putText(canvas, "step", {plot.x + plot.width / 2 - 14, plot.y + plot.height + 32}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              black, 1, cv::LINE_AA);
  std::vector<cv::Point> points;
  for (size_t k = 0; k < xs.size(); ++k) points.push_back(to_pixel(xs[k], ys[k]));
  const bool smooth = series.smooth && smoothing > 0 && xs.size() > 2;
  cv::polylines(canvas, points, false, smooth ? raw : line, smooth ? 1 : 2, cv::LINE_AA);
  if (smooth) {
    std::vector<cv::Point> averaged;
    double ema = ys.front();
    for (size_t k = 0; k < xs.size(); ++k) {
      ema = smoothing * ema + (1 - smoothing) * ys[k];
      averaged.push_back(to_pixel(xs[k], ema));
    }
    cv::polylines(canvas, averaged, false, line, 2, cv::LINE_AA);
  }
}

}  // namespace

void PlotMetricsLog(const std::vector<MetricsRecord>& records, const std::string& out_path,
                    const PlotLogOptions& options) {
  if (records.empty()) throw InputError("metrics log", "", "no records to plot");
  std::vector<Series> series;
  std::vector<std::string> loss_names;
  for (const auto& r : records) {
    for (const auto& [name, v] : r.losses) {
      if (std::find(loss_names.begin(), loss_names.end(), name) == loss_names.end()) loss_names.push_back(name);
    }
  }
  std::stable_partition(loss_names.begin(), loss_names.end(), [](const std::string& n) { return n == "total"; });
  for (const auto& name : loss_names) {
    Series s{"loss: " + name, {}, {}, true};
    for (const auto& r : records) {
      auto it = r.losses.find(name);
      s.steps.push_back(static_cast<double>(r.step));
      s.values.push_back(it == r.losses.end() ? std::nan("") : it->second);
    }
    series.push_back(std::move(s));
  }
  auto add = [&](const std::string& title, double MetricsRecord::*field) {
    Series s{title, {}, {}, false};
    for (const auto& r : records) {
      s.steps.push_back(static_cast<double>(r.step));
      s.values.push_back(r.*field);
    }
    series.push_back(std::move(s));
  };
  add("learning rate", &MetricsRecord::learning_rate);
  add("gradient norm (before clipping)", &MetricsRecord::grad_norm);
  add("throughput (views/s)", &MetricsRecord::views_per_second);
  add("peak memory (MB)", &MetricsRecord::rss_mb);

  const int columns = std::max(1, options.columns);
  const int rows = static_cast<int>((series.size() + columns - 1) / columns);
  cv::Mat canvas(rows * options.panel_height, columns * options.panel_width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t k = 0; k < series.size(); ++k) {
    const cv::Rect area(static_cast<int>(k % columns) * options.panel_width,
                        static_cast<int>(k / columns) * options.panel_height, options.panel_width,
                        options.panel_height);
    DrawPanel(canvas, area, series[k], options.smoothing);
  }
  const std::string extension = std::filesystem::path(out_path).extension().string();
  std::vector<uchar> encoded;
  bool ok = false;
  try {
    ok = !extension.empty() && cv::imencode(extension, canvas, encoded);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(out_path, "", "cannot encode an image with extension '" + extension + "'", ".png or .jpg");
  WriteFileAtomic(out_path, std::string(encoded.begin(), encoded.end()));
}

}  // namespace rrr
