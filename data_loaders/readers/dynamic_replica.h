// data_loaders/readers/dynamic_replica: reader for Dynamic Replica (facebookresearch/dynamic_stereo),
// registry name "dynamic_replica".
//
// Layout under the root (docs/datasets.md section 13):
//   <split>/frame_annotations_<split>.jgz     CO3D-style annotations with camera_name left/right
//   <split>/<paths from the annotations>      image, depth (float16-bit PNG, metres), masks, flow
// Splits: train, valid, test (the folder names). One sequence per "<sequence_name>/<camera_name>";
// params camera=left|right|both (default both) restricts the cameras.
//
// Conversions: depth DepthFromFloat16Bits (metres); pose WorldFromCamFromPyTorch3D; intrinsics
// IntrinsicsFromPyTorch3DNdc with the record's intrinsics_format (ndc_isotropic or
// ndc_norm_image_bounds). Assumption (verify): annotation paths are relative to the split folder
// (CUT3R's preprocess_dynamic_replica.py joins them with root/split). Dynamic, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterDynamicReplica(DatasetRegistry& registry);

}  // namespace rrr
