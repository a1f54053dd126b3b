// data_loaders/frame: one view of a dataset in the common representation every reader produces.
//
// Conventions (docs/conventions.md): `world_from_cam` is camera-to-world in OpenCV camera axes
// (x right, y down, z forward); intrinsics are pinhole in pixels of `image` (pixel (u, v) is the
// point (u, v), no +0.5); depth is z-depth (distance along the optical axis) in metres for metric
// datasets or in the dataset's scene units otherwise, and 0 means invalid. Readers convert every
// dataset-specific encoding into this form with the functions of conversions.h, so nothing above
// the readers ever sees a unit, an axis convention or an invalid code of a particular dataset.
//
// Images are cv::Mat (no LibTorch here): `image` CV_8UC3 in RGB order (not OpenCV's BGR),
// `depth` CV_32FC1, masks CV_8UC1 with 255 = set. Empty Mats mean "not provided".
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"

namespace rrr {

struct Frame {
  cv::Mat image;         // CV_8UC3, RGB, H x W
  cv::Mat depth;         // CV_32FC1, z-depth, 0 = invalid; same size as image, or empty
  cv::Mat valid_mask;    // CV_8UC1, 255 where depth is valid ground truth; empty when depth is empty
  cv::Mat sky_mask;      // CV_8UC1, 255 on sky (far, excluded from depth losses); optional
  cv::Mat dynamic_mask;  // CV_8UC1, 255 on moving objects; optional

  PinholeIntrinsics intrinsics;
  bool has_intrinsics = true;  // false where the dataset ships no calibration (KITTI gathered eval)
  Rigid3 world_from_cam;       // camera-to-world, OpenCV axes
  bool has_pose = false;       // true when world_from_cam is ground truth (not for e.g. KITTI depth eval)

  double timestamp = 0.0;  // seconds where the dataset has times, else the frame index
  int64_t index = 0;       // position of the frame in its sequence
  std::string name;        // file stem or id of the frame, for messages and outputs

  bool metric = false;      // depth and translation are in metres
  bool dynamic = false;     // the scene contains moving content
  bool distractor = false;  // the view does not belong to the scene (off-scene distractor)

  int width() const { return image.empty() ? depth.cols : image.cols; }
  int height() const { return image.empty() ? depth.rows : image.rows; }
};

// 255 where depth is finite and > 0, else 0.
cv::Mat ValidMaskFromDepth(const cv::Mat& depth);

// Sets non-finite and negative depth to 0 (the invalid code of our representation), in place.
void ZeroInvalidDepth(cv::Mat& depth);

// Fills valid_mask from depth when it is empty, and checks the invariants of the representation
// (types, sizes, finite intrinsics and pose). Throws InputError(source, ...) when violated, so a
// reader bug or a corrupt file is reported where the frame was made.
void FinalizeFrame(Frame& frame, const std::string& source);

}  // namespace rrr
