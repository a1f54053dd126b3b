// data_loaders/readers/co3d: reader for CO3Dv2 (facebookresearch/co3d), registry name "co3dv2".
//
// Layout under the root (docs/datasets.md section 3):
//   <category>/frame_annotations.jgz        gzipped JSON list of frame annotations (all sequences)
//   <category>/<sequence>/images/frameNNNNNN.jpg, depths/frameNNNNNN.jpg.geometric.png,
//   <category>/<sequence>/depth_masks/frameNNNNNN.png, masks/frameNNNNNN.png
//   <category>/set_lists/<set list>.json    {"train": [[sequence, frame_number, path], ...], ...}
// File paths are taken from the annotations (relative to the root). One sequence per
// "<category>/<sequence_name>", frames in frame_number order.
//
// Conversions (data_loaders/conversions.h):
//   * depth: DepthFromFloat16Bits(png, depth.scale_adjustment); pixels where the depth_masks PNG is
//     0 are invalid. Scale is COLMAP's (not metric).
//   * pose: viewpoint R, T (PyTorch3D row-vector convention, x left / y up) -> WorldFromCamFromPyTorch3D.
//   * intrinsics: IntrinsicsFromPyTorch3DNdc(focal_length, principal_point, W, H, intrinsics_format)
//     with W, H from image.size ([H, W]).
// Splits: "all" reads every sequence; "train" / "val" / "test" need params set_list=<file name>
// (e.g. set_lists_fewview_dev.json) and keep the sequences that appear in that split of each
// category's set list. Assumption (verify): a depth map whose size differs from the image is
// resized to it with nearest-neighbour sampling (the peers resize both). The object mask is not
// applied (CUT3R's optional mask_bg). Static, object-centric, not metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterCo3dV2(DatasetRegistry& registry);

}  // namespace rrr
