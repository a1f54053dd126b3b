// data_loaders/eval_readers/seven_scenes: Microsoft 7-Scenes, registry name "7scenes".
//
// Layout under the root: <scene>/seq-XX/frame-NNNNNN.{color.png, depth.png, depth.proj.png,
// pose.txt} and <scene>/{TrainSplit.txt, TestSplit.txt} ("sequenceN" lines). Sequences are named
// "<scene>/seq-XX"; split "test" (default) lists the TestSplit sequences, "train" the TrainSplit
// ones, "all" every seq-XX folder.
//
// Conversions: depth DepthFromUint16(kMillimetre, invalid 65535), then depths outside
// [1 mm, 10 m] dropped (CUT3R eval/mv_recon/data.py). params depth=proj (default) reads the
// depth re-projected into the colour camera (frame-NNNNNN.depth.proj.png) with the intrinsics the
// peers use, fx = fy = 525, cx = 320, cy = 240; depth=raw reads the unregistered Kinect depth with
// the depth camera's approximate intrinsics 585 / 585 / 320 / 240 (the colour image is then not
// pixel-aligned with it). Pose: frame-NNNNNN.pose.txt 4x4 c2w, used as stored. Params first /
// stride / max_frames (CUT3R's multi-view eval uses stride 200 = kf_every). Static, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterSevenScenes(DatasetRegistry& registry);

}  // namespace rrr
