// rrr/stream/metric_scale: the scale that puts a segment in metres -- the robust median ratio of
// metric depth to the network's raw depth over the confident pixels of the segment's anchor
// frames (paper, streaming appendix: "a single median-based scalar" per segment; the official
// code's rule, docs/r3_official.md b.4). Torch-free; the reconstructor calls it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "rrr/stream/stream_options.h"

namespace rrr {

// One frame's pixels, all H x W row-major on the network's grid. A metric value that is not
// finite or not above options.min_depth is invalid (0 is how RGB-D sensors mark a hole).
struct MetricDepthPair {
  const float* predicted = nullptr;   // raw network depth (before any scale factor)
  const float* confidence = nullptr;  // its confidence (exp + 1)
  const float* metric = nullptr;      // metric depth, metres
  std::size_t size = 0;
};

struct MetricScaleFit {
  std::optional<double> scale;  // metric / raw; none when too few pixels qualify
  long long pixels = 0;         // pixels that qualified (before trimming)
  long long used = 0;           // pixels left after trimming
  std::string reason;           // why there is no scale
};

// Ratios metric / predicted over pixels with both depths > min_depth and confidence >
// min_confidence, pooled over the frames; the ratios outside the [trim_low, trim_high] quantiles
// (linear interpolation) dropped; the median (the lower one for an even count) of the rest.
MetricScaleFit FitMetricScale(const std::vector<MetricDepthPair>& frames, const MetricScaleOptions& options);

}  // namespace rrr
