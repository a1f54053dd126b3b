// tests/export/plane_scene: an analytic scene for the exporters. A camera translates along +x in
// front of the fronto-parallel plane z = 4; each frame moves it 0.08, which shifts the image by
// exactly 2 pixels (fx 100), so every point seen in two frames lands on integer pixels in both.
#pragma once

#include <cstdint>
#include <vector>

#include "rrr/export/track_fusion.h"

namespace rrr::test {

struct PlaneScene {
  int width = 64, height = 48;
  PinholeIntrinsics intrinsics{100.0, 100.0, 32.0, 24.0};
  double plane_depth = 4.0, step = 0.08;
  std::vector<std::vector<float>> depth, confidence;
  std::vector<std::vector<uint8_t>> rgb;
  std::vector<Rigid3> world_from_cam;

  explicit PlaneScene(int frames) {
    for (int k = 0; k < frames; ++k) {
      world_from_cam.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(step * k, 0.0, 0.0));
      depth.emplace_back(static_cast<size_t>(width) * height, static_cast<float>(plane_depth));
      confidence.emplace_back(static_cast<size_t>(width) * height, 2.0f);
      std::vector<uint8_t> colour(static_cast<size_t>(width) * height * 3);
      // The plane's texture: its colour is a function of the world x, so every view agrees.
      for (int v = 0; v < height; ++v) {
        for (int u = 0; u < width; ++u) {
          const int world_u = u + 2 * k;
          uint8_t* p = colour.data() + (static_cast<size_t>(v) * width + u) * 3;
          p[0] = static_cast<uint8_t>(world_u * 2);
          p[1] = static_cast<uint8_t>(v * 5);
          p[2] = 7;
        }
      }
      rgb.push_back(colour);
    }
  }

  TrackFusionFrame Frame(int k) const {
    TrackFusionFrame f;
    f.world_from_cam = world_from_cam[static_cast<size_t>(k)];
    f.intrinsics = intrinsics;
    f.width = width;
    f.height = height;
    f.depth = depth[static_cast<size_t>(k)].data();
    f.confidence = confidence[static_cast<size_t>(k)].data();
    f.rgb = rgb[static_cast<size_t>(k)].data();
    return f;
  }
};

}  // namespace rrr::test
