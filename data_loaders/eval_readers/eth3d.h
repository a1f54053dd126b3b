// data_loaders/eval_readers/eth3d: ETH3D high-resolution multi-view scenes, registry name "eth3d".
//
// Layout under the root: <scene>/images/dslr_images/DSC_NNNN.JPG (distorted, 6048x4032),
// <scene>/dslr_calibration_jpg/{cameras,images,points3D}.txt (COLMAP text, THIN_PRISM_FISHEYE),
// <scene>/ground_truth_depth/dslr_images/DSC_NNNN.JPG (from <scene>_dslr_depth.7z), and the
// undistorted variant <scene>/images/dslr_images_undistorted/ + dslr_calibration_undistorted/
// (PINHOLE). Image files are images/<name> with <name> as listed in images.txt
// ("dslr_images/DSC_NNNN.JPG").
//
// params images=distorted (default): the distorted images with the ground-truth depth
// (ground_truth_depth/<name>, ReadRawFloat32Depth at the camera's width x height: raw
// little-endian float32, no header, despite the .JPG name; 0 / inf invalid). The depth is aligned
// with the distorted images, so the intrinsics are only the pinhole part of THIN_PRISM_FISHEYE
// (distortion not applied: an approximation away from the image centre).
// images=undistorted: the undistorted images with the exact PINHOLE calibration and no depth.
// Poses: COLMAP w2c inverted (colmap_scene.h). Static, metric (laser-scan aligned).
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterEth3d(DatasetRegistry& registry);

}  // namespace rrr
