// data_loaders/eval_readers/scannet_test: ScanNet evaluation subsets (video depth / relative
// pose of MonST3R and CUT3R), registry name "scannet_test".
//
// Reads the SensReader export of scans_test/ through the training reader "scannet"
// (data_loaders/readers/scannet.h: mm depth, c2w poses, colour resized to 640x480 with
// intrinsic_depth, frames with -inf/nan poses skipped) and takes the peers' subset: frames
// 0, 3, 6, ... , the first 90 (params first / stride / max_frames). Assumption: the subset is
// taken over the frames with valid poses (prepare_scannet.py takes raw frame indices; the two
// agree unless one of the first 270 frames has an invalid pose). Static, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterScanNetTest(DatasetRegistry& registry);

}  // namespace rrr
