// data_loaders/readers/spring: reader for the Spring benchmark (spring-benchmark.org), registry
// name "spring".
//
// Layout under the root (docs/datasets.md section 11; file numbers are 1-based):
//   train/<seq>/frame_left/frame_left_NNNN.png
//   train/<seq>/disp1_left/disp1_left_NNNN.dsp5     HDF5, dataset "disparity", 2x the image size
//   train/<seq>/cam_data/intrinsics.txt              "fx fy cx cy" per frame
//   train/<seq>/cam_data/extrinsics.txt              16 numbers per frame, row-major 4x4 w2c
// Only the train split has ground truth. One sequence per <seq>, left camera.
//
// Conversions: disparity subsampled [::2, ::2] to the image grid (as CUT3R), then
// DepthFromDisparity(fx * baseline), baseline 0.065 m (params baseline=<m>); NaN / 0 -> invalid;
// pose WorldFromCamFromExtrinsic. Assumption (verify): the disparity values are in pixels of the
// image resolution (so fx of intrinsics.txt applies), as the peers' conversion implies.
// Dynamic, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterSpring(DatasetRegistry& registry);

}  // namespace rrr
