// tests/common/drifting_clip: a generated clip for the streaming benchmarks and soak tests -- a
// textured pattern drifting and rotating slowly (the camera pans), `frames` RGB frames of h x w in
// [0, 1], written as the safetensors input `rrr reconstruct` takes ("images", 1 x T x 3 x H x W).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rrr/io/safetensors.h"

namespace rrr::testing {

inline void WriteDriftingClip(const std::string& path, int frames, int h, int w) {
  std::vector<float> images(static_cast<size_t>(frames) * 3 * h * w);
  for (int t = 0; t < frames; ++t) {
    const double a = 0.004 * t, dx = 0.15 * t, dy = 0.05 * t;
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const double u = std::cos(a) * x - std::sin(a) * y + dx, v = std::sin(a) * x + std::cos(a) * y + dy;
          const double val = 0.5 + 0.25 * std::sin(0.31 * u + 1.7 * c) + 0.25 * std::cos(0.23 * v + 0.011 * u * v / 40);
          images[((static_cast<size_t>(t) * 3 + c) * h + y) * w + x] = static_cast<float>(std::clamp(val, 0.0, 1.0));
        }
  }
  SafetensorsWriter writer;
  writer.AddFloat32("images", {1, frames, 3, h, w}, images.data());
  writer.Write(path);
}

}  // namespace rrr::testing
