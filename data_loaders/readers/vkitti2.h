// data_loaders/readers/vkitti2: reader for Virtual KITTI 2 (Naver Labs), registry name "vkitti2".
//
// Layout under the root (docs/datasets.md section 14), either the three release archives
//   vkitti_2.0.3_rgb/SceneXX/<variation>/frames/rgb/Camera_K/rgb_NNNNN.jpg
//   vkitti_2.0.3_depth/SceneXX/<variation>/frames/depth/Camera_K/depth_NNNNN.png
//   vkitti_2.0.3_textgt/SceneXX/<variation>/{intrinsic.txt, extrinsic.txt}
// or all of them merged under root/SceneXX/<variation>/ (frames/rgb, frames/depth and the two
// text files side by side, as VGGT's loader reads it). One sequence per
// "SceneXX/<variation>/Camera_K"; params camera=0|1|both (default both).
//
// Conversions: depth DepthFromUint16(cm, kCentimetre) with 65535 (655.35 m, sky/far) invalid and
// marked in sky_mask (MaskOfUint16Code); extrinsic.txt rows "frame cameraID" + 16 numbers =
// row-major w2c -> WorldFromCamFromExtrinsic; intrinsic.txt rows "frame cameraID fx fy cx cy".
// Both files have one header line. Split (CUT3R): scenes sorted, the last one is "test", the
// others "train"; "all" reads every scene. Dynamic, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterVirtualKitti2(DatasetRegistry& registry);

}  // namespace rrr
