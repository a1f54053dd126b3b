// rrr/io/image_preprocess: the official R^3 input transform, reproduced exactly.
//
// R3/utils/input_io.load_images (DUSt3R style): scale the long edge to `size` with PIL
// (LANCZOS when shrinking, BICUBIC otherwise; new side = Python round(side * size / long),
// ties to even), then centre-crop each side down to a multiple of the patch size around
// (W//2, H//2), square images to 4:3. The network input is then computed in float32 exactly
// as the official chain does it: ToTensor (/255), Normalize(0.5, 0.5), (x + 1) / 2, ImageNet
// mean/std. Video frames pass through a JPEG encode/decode first (the official code writes
// each decoded frame to a .jpg with OpenCV's default quality 95 and reads it back).
#pragma once

#include <vector>

#include "rrr/geometry/camera.h"
#include "rrr/io/pil_resize.h"

namespace rrr {

struct PreprocessedImage {
  Image8 rgb;  // resized and cropped, RGB
  int original_width = 0, original_height = 0;
  int resized_width = 0, resized_height = 0;
  int crop_left = 0, crop_top = 0;  // crop offset in the resized image

  // Intrinsics of the preprocessed image given those of the original image (pixel-corner
  // convention: x_new = x * scale - crop).
  PinholeIntrinsics Transform(const PinholeIntrinsics& original) const;
};

// `size` = 504 for the official demo; `patch` = 14. Throws InputError for empty images.
PreprocessedImage PreprocessLikeR3(const Image8& rgb, int size = 504, int patch = 14);

// The official float32 normalisation into a 3 x H x W (CHW) buffer.
std::vector<float> NormalizeForNetwork(const Image8& rgb);

// Python's round() for a double: nearest integer, ties to even.
long long PythonRound(double value);

}  // namespace rrr
