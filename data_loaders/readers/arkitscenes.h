// data_loaders/readers/arkitscenes: reader for ARKitScenes raw low-res data (apple/ARKitScenes),
// registry name "arkitscenes".
//
// Layout under the root (docs/datasets.md section 2; "raw/" may be the root itself):
//   raw/<Training|Validation>/<video_id>/lowres_wide/<video_id>_<ts>.png          256x192 RGB
//   raw/<Training|Validation>/<video_id>/lowres_depth/<video_id>_<ts>.png         uint16 mm
//   raw/<Training|Validation>/<video_id>/lowres_wide_intrinsics/<video_id>_<ts>.pincam  "w h fx fy cx cy"
//   raw/<Training|Validation>/<video_id>/lowres_wide.traj      "ts rx ry rz tx ty tz" per line, w2c
// Splits: "train" = Training, "test" / "val" = Validation. One sequence per video; frames are the
// lowres_wide images in timestamp order (ts has 3 decimals in the names).
//
// Conversions: depth DepthFromUint16(mm), resized to the image (nearest) if sizes differ; the
// trajectory's axis-angle + translation is a w2c (MatrixFromAxisAngle, WorldFromCamFromExtrinsic);
// the c2w pose at an image's timestamp is InterpolatePose between the two bracketing trajectory
// samples (linear translation, slerp rotation -- the peers use squad); images outside the
// trajectory's time range are dropped. The .pincam of an image is found at the same timestamp or
// +-0.001 s (CUT3R's search). Assumption: the peers' "sky up" re-orientation of portrait videos is
// not applied (pose and K stay consistent without it). Static, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterArkitScenes(DatasetRegistry& registry);

}  // namespace rrr
