#include "rrr/io/image_preprocess.h"

#include <cmath>

#include "rrr/core/error.h"

namespace rrr {

long long PythonRound(double value) {
  // Round half to even, independent of the floating-point environment.
  const double floor_value = std::floor(value);
  const double diff = value - floor_value;
  if (diff > 0.5) return static_cast<long long>(floor_value) + 1;
  if (diff < 0.5) return static_cast<long long>(floor_value);
  const long long f = static_cast<long long>(floor_value);
  return (f % 2 == 0) ? f : f + 1;
}

PinholeIntrinsics PreprocessedImage::Transform(const PinholeIntrinsics& k) const {
  const double sx = static_cast<double>(resized_width) / original_width;
  const double sy = static_cast<double>(resized_height) / original_height;
  return k.Scaled(sx, sy).Cropped(crop_left, crop_top);
}

PreprocessedImage PreprocessLikeR3(const Image8& rgb, int size, int patch) {
  if (rgb.width <= 0 || rgb.height <= 0) throw InputError("image", "", "empty image", "a non-empty image");
  if (rgb.channels != 3) throw InputError("image", "", "not an RGB image", "3 channels");
  if (size <= 0 || patch <= 0) throw InputError("option", "size", "size and patch must be positive", "> 0");
  PreprocessedImage out;
  out.original_width = rgb.width;
  out.original_height = rgb.height;
  const double scale = static_cast<double>(size) / std::max(rgb.width, rgb.height);
  out.resized_width = static_cast<int>(PythonRound(rgb.width * scale));
  out.resized_height = static_cast<int>(PythonRound(rgb.height * scale));
  const Image8 resized =
      PilResize(rgb, out.resized_width, out.resized_height, scale < 1 ? PilFilter::kLanczos : PilFilter::kBicubic);
  const int w = resized.width, h = resized.height;
  const int cx = w / 2, cy = h / 2;
  const int halfw = ((2 * cx) / patch) * patch / 2;
  double halfh = ((2 * cy) / patch) * patch / 2;
  if (w == h) halfh = 3.0 * halfw / 4.0;  // square images are cropped to 4:3 (square_ok=False)
  // PIL's crop rounds a float box with Python's round.
  const long long left = PythonRound(cx - halfw), right = PythonRound(cx + halfw);
  const long long top = PythonRound(cy - halfh), bottom = PythonRound(cy + halfh);
  if (right <= left || bottom <= top) {
    throw InputError("image", "", "image too small for a " + std::to_string(patch) + "-pixel crop",
                     "at least " + std::to_string(patch) + " pixels on each side after resizing");
  }
  out.crop_left = static_cast<int>(left);
  out.crop_top = static_cast<int>(top);
  out.rgb =
      PilCrop(resized, out.crop_left, out.crop_top, static_cast<int>(right - left), static_cast<int>(bottom - top));
  return out;
}

std::vector<float> NormalizeForNetwork(const Image8& rgb) {
  RRR_CHECK(rgb.channels == 3);
  const float mean[3] = {0.485f, 0.456f, 0.406f};
  const float std_dev[3] = {0.229f, 0.224f, 0.225f};
  const size_t plane = static_cast<size_t>(rgb.width) * rgb.height;
  std::vector<float> out(3 * plane);
  for (size_t i = 0; i < plane; ++i) {
    for (int c = 0; c < 3; ++c) {
      float x = static_cast<float>(rgb.pixels[i * 3 + c]) / 255.0f;  // ToTensor
      x = (x - 0.5f) / 0.5f;                                         // Normalize(0.5, 0.5)
      x = (x + 1.0f) / 2.0f;                                         // R3.forward: [-1, 1] -> [0, 1]
      out[c * plane + i] = (x - mean[c]) / std_dev[c];               // ImageNet
    }
  }
  return out;
}

}  // namespace rrr
