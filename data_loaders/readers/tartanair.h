// data_loaders/readers/tartanair: reader for TartanAir v1 (castacks), registry name "tartanair".
//
// Layout under the root (docs/datasets.md section 12; castacks/tartanair_tools data_type.md):
//   <env>/<Easy|Hard>/<Pxxx>/image_left/NNNNNN_left.png
//   <env>/<Easy|Hard>/<Pxxx>/depth_left/NNNNNN_left_depth.npy     float32 metres
//   <env>/<Easy|Hard>/<Pxxx>/pose_left.txt                          one "tx ty tz qx qy qz qw" per frame
// (and the same with "right"). One sequence per trajectory, named "<env>/<Easy|Hard>/<Pxxx>"; frame
// i is line i of the pose file and image NNNNNN = i. Params: camera=left|right (default left).
//
// Conversions:
//   * pose: the file holds the camera body pose (x forward, y right, z down) in a world NED frame;
//     OpenCvFromNedCamera turns it into the OpenCV camera's c2w (world frame unchanged, still NED).
//   * depth: float32 metres; values >= 1000 are sky (TartanAir stores ~10000 there, not inf): they
//     go to sky_mask and become 0 (invalid), as CUT3R treats >= 1000 as sky.
//   * intrinsics: fixed fx = fy = 320, cx = 320, cy = 240 at 640x480 (90 degree FOV).
// Assumption (verify): cx = 320, cy = 240 are taken as given in rrr's integer-pixel-centre
// convention (the toolkit does not say whether its centres are at +0.5). Split: every trajectory
// is read for any split (CUT3R trains on all). Mostly static, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterTartanAir(DatasetRegistry& registry);

}  // namespace rrr
