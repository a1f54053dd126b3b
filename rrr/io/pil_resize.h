// rrr/io/pil_resize: image resampling that reproduces Pillow's Image.resize bit for bit.
//
// The official R^3 and DUSt3R-style input code resizes with PIL (LANCZOS when shrinking,
// BICUBIC when enlarging). OpenCV's INTER_LANCZOS4 / INTER_CUBIC use fixed 8x8 / 4x4 kernels
// without widening them on downscaling, so they give different pixels; to feed the network
// exactly what the official code feeds it, this is Pillow's separable convolution (filter
// support scaled by the downscale factor, 22-bit fixed-point coefficients, a horizontal pass
// rounded to 8 bits, then a vertical pass), checked against Pillow 9.4 outputs in the tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rrr {

enum class PilFilter { kNearest, kBox, kBilinear, kBicubic, kLanczos };

// An 8-bit interleaved image (row-major, `channels` bytes per pixel).
struct Image8 {
  int width = 0, height = 0, channels = 3;
  std::vector<uint8_t> pixels;  // size width * height * channels

  Image8() = default;
  Image8(int w, int h, int c) : width(w), height(h), channels(c), pixels(static_cast<size_t>(w) * h * c) {}
  uint8_t* Row(int y) { return pixels.data() + static_cast<size_t>(y) * width * channels; }
  const uint8_t* Row(int y) const { return pixels.data() + static_cast<size_t>(y) * width * channels; }
};

// Image.resize((width, height), filter) on an 8-bit image with any number of channels.
Image8 PilResize(const Image8& image, int width, int height, PilFilter filter);

// Image.crop((left, top, left + width, top + height)) with integer box; pixels outside the
// image are 0, as in PIL.
Image8 PilCrop(const Image8& image, int left, int top, int width, int height);

}  // namespace rrr
