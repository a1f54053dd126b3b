// rrr/io/known_intrinsics: the camera intrinsics a user knows, in the forms users hold them, for
// `rrr reconstruct --intrinsics`:
//   "fx,fy,cx,cy"      four numbers (pixels of the original images)
//   K.txt / K.npy      a 3x3 matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (9 numbers, whitespace or
//                      comma separated, '#' comments; or a numpy (3, 3) array), OpenCV's convention
//   cameras.txt / .bin a COLMAP model's cameras: one camera (or several with equal parameters) of a
//                      pinhole model, or of a distortion model whose distortion is zero
// rrr's pixel convention has pixel (u, v) at the point (u, v), like OpenCV's calibration; COLMAP
// puts pixel centres at +0.5, so its principal point is moved by -0.5.
#pragma once

#include <cstdint>
#include <string>

#include "rrr/geometry/camera.h"

namespace rrr {

struct KnownIntrinsics {
  PinholeIntrinsics intrinsics;   // rrr's convention, pixels of the original images
  int64_t width = 0, height = 0;  // the image size the file states (COLMAP), else 0
  std::string form;               // "values", "matrix" or "colmap" (for the log)
};

// An existing file is read as a matrix or COLMAP cameras file (by name: cameras.txt / cameras.bin are
// COLMAP's, .npy a matrix, other text a matrix); anything else is parsed as "fx,fy,cx,cy".
// InputError naming the file (or --intrinsics) and what was expected.
KnownIntrinsics ParseKnownIntrinsics(const std::string& argument);

}  // namespace rrr
