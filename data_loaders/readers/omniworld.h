// data_loaders/readers/omniworld: reader for OmniWorld-Game (yangzhou24/OmniWorld), registry name
// "omniworld_game".
//
// Layout under the root (docs/datasets.md section 8; the official scripts/utils.py):
//   <scene>/color/NNNNNN.png, <scene>/depth/NNNNNN.png (uint16, nonlinear code)
//   <scene>/split_info.json          {"split": [[frame indices of split 0], [split 1], ...]}
//   <scene>/camera/split_<k>.json    focals (per frame), cx, cy (scalar or per frame),
//                                    quats (per frame, w x y z), trans (per frame): w2c, OpenCV axes
// One sequence per "<scene>/split_<k>"; frames are the split's indices in the listed order.
//
// Conversions: depth OmniWorldDepthFromPng (conversions_extra.h; near 1, far 1000, too-near and sky
// codes -> 0); pose: w2c from the wxyz quaternion and translation -> WorldFromCamFromExtrinsic;
// intrinsics fx = fy = focal, cx - 0.5, cy - 0.5: the official back-projection uses pixel centres
// (u + 0.5, v + 0.5), rrr puts them at integers. Dynamic, metric after decoding (the official
// point-cloud script back-projects depth with these poses directly).
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterOmniWorldGame(DatasetRegistry& registry);

}  // namespace rrr
