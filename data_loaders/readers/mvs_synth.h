// data_loaders/readers/mvs_synth: reader for MVS-Synth (GTA-V renderings), registry name "mvs_synth".
//
// Layout under the root (docs/datasets.md section 7; CUT3R's preprocess_mvs_synth.py):
//   GTAV_<res>/<seq 0000..0119>/images/NNNN.png
//   GTAV_<res>/<seq>/depths/NNNN.exr          single-channel float, inf = sky
//   GTAV_<res>/<seq>/poses/NNNN.json          f_x, f_y, c_x, c_y, extrinsic (4x4 w2c)
// params resolution=720|540|1080 (default 720). Every sequence is read for any split.
//
// Conversions: EXR read through OpenCV (OPENCV_IO_ENABLE_OPENEXR is set before the first read;
// works with Debian's OpenCV 4.6); inf / non-finite -> 0 and sky_mask. Pose: c2w =
// R_swap * inverse(extrinsic) with R_swap exchanging world x and y, as CUT3R does: the stored
// extrinsics map a left-handed world (their rotation has determinant -1), and the swap relabels the
// world into a right-handed frame; the camera frame is untouched. A pose whose rotation is not
// proper after the swap is an InputError. CUT3R tags the dataset dynamic; metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterMvsSynth(DatasetRegistry& registry);

}  // namespace rrr
