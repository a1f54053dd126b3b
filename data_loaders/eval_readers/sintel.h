// data_loaders/eval_readers/sintel: MPI Sintel (video depth / camera pose evaluation), registry
// name "sintel".
//
// Layout under the root (the `training/` folder of the release plus the depth/camera package):
//   <pass>/<seq>/frame_NNNN.png            1024x436, pass "final" (default) or "clean"
//   depth/<seq>/frame_NNNN.dpt             float32 depth (ReadSintelDepth)
//   camdata_left/<seq>/frame_NNNN.cam      K and the 3x4 w2c extrinsic (ReadSintelCamera)
// Sequences are the folders of depth/; by default only the 14 evaluation sequences of
// CUT3R / MonST3R (alley_2, ambush_4, ambush_5, ambush_6, cave_2, cave_4, market_2, market_5,
// market_6, shaman_3, sleeping_1, sleeping_2, temple_2, temple_3) that exist under the root;
// params set=all lists every sequence. Frames are the .dpt files in name order.
//
// Conversions: pose = WorldFromCamFromExtrinsic(cam's w2c); intrinsics from cam's K
// (fx = K00, fy = K11, cx = K02, cy = K12). Depth used as stored (Sintel units, not metric).
// Assumption: the "final" pass is the default, as in MonST3R's eval scripts (verify); params
// pass=clean selects the other. Params also first / stride / max_frames (default all). Dynamic.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterSintel(DatasetRegistry& registry);

}  // namespace rrr
