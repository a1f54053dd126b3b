// data_loaders/readers/scannet: reader for ScanNet v2 training scans, registry name "scannet".
//
// Layout under the root: the SensReader export of each .sens file (docs/datasets.md section 9;
// the layout CUT3R's preprocess_scannet.py reads):
//   scans_train/<sceneXXXX_YY>/color/<i>.jpg          1296x968 colour
//   scans_train/<sceneXXXX_YY>/depth/<i>.png          640x480 uint16, millimetres
//   scans_train/<sceneXXXX_YY>/pose/<i>.txt           4x4 c2w, OpenCV axes
//   scans_train/<sceneXXXX_YY>/intrinsic/intrinsic_depth.txt   4x4, top-left 3x3 = K at 640x480
// Split "train" reads scans_train/ (or scans/ when there is no scans_train/), "test" scans_test/.
// One sequence per scene; frames are the pose files in numeric order.
//
// Conversions: depth DepthFromUint16(mm); pose used as stored (c2w, OpenCV); frames whose pose
// file holds -inf / nan (ScanNet's tracking failures) are skipped, as the peers do. The colour
// image is resized to the depth resolution (area interpolation) and intrinsic_depth is used, as
// in CUT3R. Assumption: the small colour/depth sensor offset (extrinsic_color vs
// extrinsic_depth) is ignored, as every peer does. Static, metric. (The 90-frame evaluation
// subsets are read by the evaluation reader, not here.)
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterScanNet(DatasetRegistry& registry);

}  // namespace rrr
