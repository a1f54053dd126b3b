// data_loaders/readers/scannetpp: reader for the ScanNet++ iPhone stream (scannetpp/scannetpp),
// registry name "scannetpp".
//
// Layout under the root (the official release): data/<scene>/iphone/rgb/frame_NNNNNN.jpg
// (1920x1440), data/<scene>/iphone/depth/frame_NNNNNN.png (uint16 mm, 256x192),
// data/<scene>/iphone/pose_intrinsic_imu.json ({"frame_NNNNNN": {"intrinsic": 3x3 at the RGB
// resolution, "aligned_pose": 4x4 c2w in the laser-scan frame, "pose", "timestamp", ...}}).
// (The rgb/depth folders are extracted from the release's rgb.mkv / depth.bin with the toolkit.)
// One sequence per scene; frames are the json entries whose rgb and depth files exist, in key order.
//
// Conversions, as the toolkit's iphone/arkit_pcl.py back-projects: aligned_pose is c2w with OpenCV
// axes (X_world = pose * K^-1 (u, v, 1) z); the RGB image is resized (bilinear) to the depth
// resolution and K scaled by depth width / RGB width; depth DepthFromUint16(mm). Every split reads
// every scene under data/ (the official split lists are not applied). The DSLR stream (fisheye, no
// depth; peers render depth from the mesh) is not read. Static, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterScanNetPP(DatasetRegistry& registry);

}  // namespace rrr
