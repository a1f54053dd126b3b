// data_loaders/eval_readers/kitti_depth: KITTI depth (video depth evaluation), registry name
// "kitti_depth".
//
// Layout under the root: MonST3R's gathered evaluation subset (prepare_kitti.py), i.e. the
// folder depth_selection/val_selection_cropped/ holding
//   image_gathered/<drive>_02/NNNNNNNNNN.png                 colour (image_02)
//   groundtruth_depth_gathered/<drive>_02/NNNNNNNNNN.png     uint16 depth
// One sequence per drive folder of groundtruth_depth_gathered/; frames in name order, the first
// 110 by default (the subset already holds 110; params first / stride / max_frames).
//
// Conversions: depth DepthFromUint16(kKittiDepthUnit) (value / 256 m, 0 = no LiDAR return).
// The gathered layout carries no calibration and the video-depth evaluation uses no poses, so
// frames have has_intrinsics = false and has_pose = false. Dynamic, metric, sparse depth.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterKittiDepth(DatasetRegistry& registry);

}  // namespace rrr
