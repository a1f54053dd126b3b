// data_loaders/readers/wildrgbd: reader for WildRGB-D (wildrgbd.github.io), registry name "wildrgbd".
//
// Layout under the root (docs/datasets.md section 15):
//   <category>/scenes/<scene>/rgb/NNNNN.png, depth/NNNNN.png (uint16 mm), masks/NNNNN.png
//   <category>/scenes/<scene>/metadata        JSON: K (9 numbers, column-major), w, h
//   <category>/scenes/<scene>/cam_poses.txt   "frame_idx" + 16 numbers (row-major 4x4 c2w) per line
//   <category>/{camera_eval_list.json, nvs_list.json}   {"train": [...], "test": [...]} scene lists
// One sequence per "<category>/<scene>"; frames are the cam_poses.txt rows.
//
// Conversions: depth DepthFromUint16(mm); K = reshape(9, 3x3) transposed (column-major storage);
// poses used as stored (c2w, OpenCV axes). Splits (CUT3R): "train" = scenes in the "train" list of
// both json files, "test" = the others, "all" = every scene. Assumption (verify): the list
// entries are scene folder names (a "scenes/" prefix is stripped). Static objects, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterWildRgbd(DatasetRegistry& registry);

}  // namespace rrr
