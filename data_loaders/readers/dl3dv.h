// data_loaders/readers/dl3dv: reader for DL3DV-10K (DL3DV-10K/DL3DV-10K-Sample), registry name "dl3dv".
//
// Layout under the root (docs/datasets.md section 4): scenes either directly under the root or one
// level down (<1K..11K>/<hash>/); a scene is a folder with a nerfstudio transforms.json:
//   fl_x, fl_y, cx, cy, w, h (k1, k2, p1, p2 ignored), frames: [{file_path, transform_matrix}]
// Image files are file_path relative to the scene; params images=<folder> (e.g. images_4, the 960p
// frames) replaces the first folder of file_path. One sequence per scene ("<1K>/<hash>" or
// "<hash>"), frames in file_path order.
//
// Conversions: transform_matrix is c2w in OpenGL / nerfstudio axes -> OpenCvFromOpenGlCamera. The
// intrinsics are given for w x h; when the first image of a scene has another size (a downsampled
// images_N folder) they are scaled by its size / (w, h) (PinholeIntrinsics::Scaled). No depth: the
// release has none (CUT3R's COLMAP-MVS depth is not part of it). Assumption (verify): the lens
// distortion in transforms.json is small enough to ignore for training crops (it is not undone).
// Static, not metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterDl3dv(DatasetRegistry& registry);

}  // namespace rrr
