// train/pose_targets: ground-truth supervision tensors of a batch of clips, built from the data
// layer's double-precision poses (rrr/geometry) -- the one place where training crosses from
// Eigen to tensors.
//
// Scene scale (docs/training.md): translations are divided by s, by default the mean over the
// clip's frames of the per-frame median of valid ground-truth depth (frames without valid depth are
// skipped), or (SceneScaleSource::kFirstFrame) the median of the first frame with valid depth. A
// clip without any depth falls back to the mean distance of its camera centres from their centroid,
// and to 1 when that is 0. With the paper's depth loss a translation of 1 means "one typical scene
// depth", the unit of the median-normalised depth maps; with DepthNormalization::kSceneScale the
// depth itself is supervised in the unit s.
#pragma once

#include <vector>

#include <torch/types.h>

#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"
#include "train/losses.h"
#include "train/train_modes.h"

namespace rrr {

// Ground-truth cameras of one clip (S frames).
struct ClipCameras {
  std::vector<Rigid3> world_from_cam;  // c2w, OpenCV axes
  std::vector<bool> has_pose;          // false: the frame has no pose ground truth
  std::vector<PinholeIntrinsics> intrinsics;
  int image_height = 0, image_width = 0;  // pixels of the images the intrinsics refer to
};

// s per clip: depth (B,S,H,W) ground truth, mask (B,S,H,W) bool; clips without valid depth get
// the camera-centre fallback from `clips` (see the header comment). Returns B scales (> 0).
std::vector<double> SceneScales(const torch::Tensor& depth, const torch::Tensor& mask,
                                const std::vector<ClipCameras>& clips,
                                SceneScaleSource source = SceneScaleSource::kClipMean);

// Relative targets of every ordered pair: [b, i, j] = w2c_j * c2w_i, translation / scale[b].
RelativePoseTargets MakeRelativePoseTargets(const std::vector<ClipCameras>& clips,
                                            const std::vector<double>& scene_scale,
                                            torch::Dtype dtype = torch::kFloat32);

// (B,S,9) stage-1 targets [t / s, q xyzw (unit), fov_h, fov_w]: the c2w pose of each frame in the
// frame of the clip's first camera, i.e. w2c_0 * c2w_j -- what DA3's absolute decoder encodes
// (its pose_enc decodes to c2w; docs/model.md). Frame 0 must have a pose.
torch::Tensor MakeAbsolutePoseTargets(const std::vector<ClipCameras>& clips, const std::vector<double>& scene_scale,
                                      torch::Dtype dtype = torch::kFloat32);

// (B,S,2) [fov_h, fov_w] in radians: fov_h = 2 atan((H/2) / fy), fov_w = 2 atan((W/2) / fx),
// the inverse of the network's FovToFocal.
torch::Tensor MakeFovTargets(const std::vector<ClipCameras>& clips, torch::Dtype dtype = torch::kFloat32);

// (B,S) bool: frame has a pose.
torch::Tensor PoseValidity(const std::vector<ClipCameras>& clips);

}  // namespace rrr
