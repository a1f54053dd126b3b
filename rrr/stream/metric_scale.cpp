// rrr/stream/metric_scale: median metric / predicted depth ratio with quantile trimming.
#include "rrr/stream/metric_scale.h"

#include <algorithm>
#include <cmath>

namespace rrr {
namespace {

// torch.quantile's default (linear interpolation between the closest ranks) on sorted values.
double SortedQuantile(const std::vector<double>& sorted, double q) {
  const double position = q * static_cast<double>(sorted.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

}  // namespace

MetricScaleFit FitMetricScale(const std::vector<MetricDepthPair>& frames, const MetricScaleOptions& options) {
  MetricScaleFit fit;
  std::vector<double> ratios;
  for (const MetricDepthPair& f : frames) {
    for (std::size_t k = 0; k < f.size; ++k) {
      const float pred = f.predicted[k], metric = f.metric[k], conf = f.confidence[k];
      if (!std::isfinite(pred) || !std::isfinite(metric) || !std::isfinite(conf)) continue;
      if (pred > options.min_depth && metric > options.min_depth && conf > options.min_confidence) {
        ratios.push_back(static_cast<double>(metric) / static_cast<double>(pred));
      }
    }
  }
  fit.pixels = static_cast<long long>(ratios.size());
  if (fit.pixels < options.min_pixels) {
    fit.reason = std::to_string(fit.pixels) +
                 " pixels with a valid metric depth and a confident prediction (metric.min_pixels " +
                 std::to_string(options.min_pixels) + ")";
    return fit;
  }
  std::sort(ratios.begin(), ratios.end());
  const double low = SortedQuantile(ratios, options.trim_low), high = SortedQuantile(ratios, options.trim_high);
  std::vector<double> kept;
  kept.reserve(ratios.size());
  for (double r : ratios) {
    if (r >= low && r <= high) kept.push_back(r);
  }
  fit.used = static_cast<long long>(kept.size());
  if (kept.empty()) {
    fit.reason = "no ratio left inside the trim quantiles";
    return fit;
  }
  fit.scale = kept[(kept.size() - 1) / 2];
  return fit;
}

}  // namespace rrr
