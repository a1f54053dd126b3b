// data_loaders/eval_readers/dl3dv_benchmark: DL3DV-Benchmark (140 scenes), registry name
// "dl3dv_benchmark".
//
// Layout under the root (docs/datasets.md: "(verify paths)"): <scene>/transforms.json
// (nerfstudio) and the images it names (file_path, e.g. "images/frame_00001.png"). params
// downscale=N reads images_N/ instead of images/ (the prefix of file_path is replaced) and
// divides the intrinsics by N. One sequence per scene, frames in file_path order.
//
// transforms.json: global fl_x, fl_y, cx, cy (pixels, COLMAP pixel-centre convention: rrr's
// cx = cx - 0.5 after scaling), w, h; distortion k1, k2, p1, p2 is ignored (the benchmark's images
// are undistorted by nerfstudio's COLMAP pipeline -- assumption, verify); frames[].transform_matrix
// = c2w in OpenGL axes -> OpenCvFromOpenGlCamera. No depth. Static, not metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterDl3dvBenchmark(DatasetRegistry& registry);

}  // namespace rrr
