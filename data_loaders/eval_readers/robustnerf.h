// data_loaders/eval_readers/robustnerf: RobustNeRF scenes (android, crab, statue, yoda, ...),
// registry name "robustnerf".
//
// Layout under the root (LLFF / COLMAP style; docs/datasets.md marks it "(verify layout)"):
// <scene>/sparse/0/{cameras,images,points3D}.bin and <scene>/images/ (full resolution) or
// <scene>/images_N/ (downscaled by N; params downscale=N, intrinsics divided by N). One sequence
// per scene, frames in image-name order. No depth. Poses: COLMAP w2c inverted.
// Distractors: assumption (verify): images whose name contains "clutter" or "extra" are the
// cluttered captures with transient distractors and are flagged `distractor`; "clean" images are
// not. Static scene with distractors, not metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterRobustNerf(DatasetRegistry& registry);

}  // namespace rrr
