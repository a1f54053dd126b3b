// rrr/export/frame_points: the pixels of a frame that become points -- one rule for points.ply (the
// writer, rrr convert --to ply) and the COLMAP tracks: confidence at least the frame's `quantile`
// quantile (the element at quantile x (n - 1) of the sorted confidences; 0 keeps all), depth positive
// and finite, every `stride`-th pixel in x and y from (0, 0).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"

namespace rrr {

// The confidence a pixel needs (-infinity for quantile 0).
inline float ConfidenceThreshold(const float* confidence, int64_t n, double quantile) {
  if (!(quantile > 0.0) || n <= 0) return -std::numeric_limits<float>::infinity();
  std::vector<float> sorted(confidence, confidence + n);
  const size_t at = static_cast<size_t>(quantile * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(at), sorted.end());
  return sorted[at];
}

inline bool UsablePixel(float depth, float confidence, float threshold) {
  return depth > 0.0f && std::isfinite(depth) && confidence >= threshold;
}

// Calls emit(world point, rgb, confidence) for each kept pixel in row-major order; `rgb` (H x W x 3)
// may be null (grey 128).
template <typename Emit>
void ForEachConfidentPoint(const float* depth, const float* confidence, const uint8_t* rgb, int width, int height,
                           const PinholeIntrinsics& intrinsics, const Rigid3& world_from_cam, double quantile,
                           int stride, const Emit& emit) {
  const float threshold = ConfidenceThreshold(confidence, static_cast<int64_t>(width) * height, quantile);
  for (int v = 0; v < height; v += stride) {
    for (int u = 0; u < width; u += stride) {
      const int64_t p = static_cast<int64_t>(v) * width + u;
      const float d = depth[p], c = confidence[p];
      if (!UsablePixel(d, c, threshold)) continue;
      const std::array<uint8_t, 3> colour = rgb != nullptr
                                                ? std::array<uint8_t, 3>{rgb[p * 3], rgb[p * 3 + 1], rgb[p * 3 + 2]}
                                                : std::array<uint8_t, 3>{128, 128, 128};
      emit(world_from_cam * (static_cast<double>(d) * intrinsics.Ray(u, v)), colour, c);
    }
  }
}

}  // namespace rrr
