// data_loaders/view_preprocess: a loaded Frame -> the network's view (resized / cropped to
// multiples of 14 with intrinsics updated, optional training colour augmentation, ImageNet
// normalisation), and the scene normalisation of a clip's training targets.
//
// Resize rules (options.resize):
//  * "r3": the official R^3 input transform (rrr/io/image_preprocess.h, docs/r3_official.md
//    section d): long side to 504 with Pillow's filters, then centre-crop each side down to a
//    multiple of 14 (square images to 4:3). Depth and masks follow with nearest-neighbour
//    resizing and the same crop.
//  * "da3": DA3's rule: long side to 504, the other side to the nearest multiple of 14 (aspect
//    changes slightly, nothing is cropped); OpenCV area / cubic filter.
//  * a target size (target_width x target_height, both set): the image is resized to cover it
//    (scale max(W / w, H / h), Pillow's filters as in "r3") and centre-cropped to exactly that size;
//    the training shapes of data_loaders/clip_shape.h.
// Intrinsics: K.Scaled(W'/W, H'/H).Cropped(left, top), as PreprocessedImage::Transform does.
//
// Scene normalisation (NormalizeClipScene), used for the training targets: poses are expressed
// relative to the clip's first view (its camera becomes the identity), then depths and
// translations are divided by the mean distance from the first camera centre of all valid
// depth points of the clip (DUSt3R / CUT3R's "avg_dis" normalisation). Metric clips keep the
// scale factor so metric losses can undo it.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "data_loaders/frame.h"
#include "rrr/core/options.h"

namespace rrr {

struct ViewPreprocessOptions {
  std::string resize = "r3";  // "r3" (official crop rule) or "da3" (nearest multiple of 14)
  int long_side = 504;        // target long side in pixels
  int patch = 14;             // sides become multiples of this
  int target_width = 0;       // > 0 with target_height: cover-resize and centre-crop to this size
  int target_height = 0;
  bool augment = false;     // colour augmentation (training only)
  double brightness = 0.2;  // brightness factor drawn from [1 - b, 1 + b]
  double contrast = 0.2;    // contrast factor drawn from [1 - c, 1 + c]
  double saturation = 0.2;  // saturation factor drawn from [1 - s, 1 + s]

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct NetworkView {
  int width = 0, height = 0;
  std::vector<float> image;  // 3 x H x W, ImageNet-normalised ((x / 255 - mean) / std)
  cv::Mat depth;             // CV_32FC1 H x W, 0 = invalid (empty if the frame had none)
  cv::Mat valid_mask;        // CV_8UC1
  PinholeIntrinsics intrinsics;
  bool has_intrinsics = true;
  Rigid3 world_from_cam;
  bool has_pose = false;
  bool metric = false;
};

// `rng` draws the augmentation (only used when options.augment).
NetworkView PreprocessView(const Frame& frame, const ViewPreprocessOptions& options, std::mt19937_64* rng = nullptr);

// The DA3 target size for an image of width x height.
void Da3TargetSize(int width, int height, int long_side, int patch, int* out_width, int* out_height);

// Normalises a clip in place (see the header comment); returns the scale divided out (1 when the
// clip has no valid depth). Requires poses on every view.
double NormalizeClipScene(std::vector<NetworkView>& views);

}  // namespace rrr
