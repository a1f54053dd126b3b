// data_loaders/eval_readers/nrgbd: Neural RGB-D scenes (NRGBD), registry name "nrgbd".
//
// Layout under the root: <scene>/{images/img<i>.png, depth/depth<i>.png, poses.txt}; frames are
// the images in numeric order of <i>. poses.txt is one 4-line block (a 4x4 matrix) per image;
// a block containing nan marks a frame without ground truth, which is skipped. A block count
// different from the image count is an InputError.
//
// Conversions: pose = OpenCvFromOpenGlCamera(block) (c2w with OpenGL axes, CUT3R load_poses);
// depth DepthFromUint16(kMillimetre), depth > 10 m dropped. Intrinsics (not in the files):
// f = 554.2562584220408, cx = 320, cy = 240 at 640x480. Params first / stride / max_frames
// (CUT3R's eval uses stride 500 = kf_every). Static, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterNrgbd(DatasetRegistry& registry);

}  // namespace rrr
