// data_loaders/frame: validity masks and the invariants of the common frame representation.
#include "data_loaders/frame.h"

#include <cmath>

#include "rrr/core/error.h"

namespace rrr {

cv::Mat ValidMaskFromDepth(const cv::Mat& depth) {
  RRR_CHECK(depth.type() == CV_32FC1) << "depth must be CV_32FC1";
  cv::Mat mask(depth.size(), CV_8UC1);
  for (int r = 0; r < depth.rows; ++r) {
    const float* d = depth.ptr<float>(r);
    uint8_t* m = mask.ptr<uint8_t>(r);
    for (int c = 0; c < depth.cols; ++c) m[c] = (std::isfinite(d[c]) && d[c] > 0.0f) ? 255 : 0;
  }
  return mask;
}

void ZeroInvalidDepth(cv::Mat& depth) {
  RRR_CHECK(depth.type() == CV_32FC1) << "depth must be CV_32FC1";
  for (int r = 0; r < depth.rows; ++r) {
    float* d = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      if (!std::isfinite(d[c]) || d[c] < 0.0f) d[c] = 0.0f;
    }
  }
}

static void CheckMask(const cv::Mat& mask, const cv::Size& size, const std::string& source, const char* field) {
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1 || mask.size() != size) {
    throw InputError(source, field, "mask has the wrong type or size",
                     "CV_8UC1 of " + std::to_string(size.width) + "x" + std::to_string(size.height));
  }
}

void FinalizeFrame(Frame& frame, const std::string& source) {
  if (frame.image.empty() && frame.depth.empty()) {
    throw InputError(source, "frame " + frame.name, "frame has neither an image nor depth");
  }
  if (!frame.image.empty() && frame.image.type() != CV_8UC3) {
    throw InputError(source, "image", "image has the wrong pixel type", "8-bit RGB (CV_8UC3)");
  }
  const cv::Size size = frame.image.empty() ? frame.depth.size() : frame.image.size();
  if (!frame.depth.empty()) {
    if (frame.depth.type() != CV_32FC1) {
      throw InputError(source, "depth", "depth has the wrong pixel type", "float32 (CV_32FC1)");
    }
    if (frame.depth.size() != size) {
      throw InputError(source, "depth",
                       "depth is " + std::to_string(frame.depth.cols) + "x" + std::to_string(frame.depth.rows) +
                           " but the image is " + std::to_string(size.width) + "x" + std::to_string(size.height),
                       "depth of the image's size");
    }
    ZeroInvalidDepth(frame.depth);
    if (frame.valid_mask.empty()) frame.valid_mask = ValidMaskFromDepth(frame.depth);
  }
  CheckMask(frame.valid_mask, size, source, "valid_mask");
  CheckMask(frame.sky_mask, size, source, "sky_mask");
  CheckMask(frame.dynamic_mask, size, source, "dynamic_mask");
  if (frame.has_intrinsics) frame.intrinsics.Check(source);
  if (frame.has_pose && !frame.world_from_cam.AllFinite()) {
    throw InputError(source, "pose", "camera pose is not finite", "a finite camera-to-world transform");
  }
}

}  // namespace rrr
