// train/pose_targets: see pose_targets.h. Targets are computed in double and converted once.
#include "train/pose_targets.h"

#include <cmath>

#include <torch/torch.h>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

int64_t CheckedFrameCount(const std::vector<ClipCameras>& clips) {
  RRR_CHECK(!clips.empty()) << "empty batch";
  const int64_t frames = static_cast<int64_t>(clips[0].world_from_cam.size());
  for (const ClipCameras& clip : clips) {
    RRR_CHECK(static_cast<int64_t>(clip.world_from_cam.size()) == frames &&
              static_cast<int64_t>(clip.has_pose.size()) == frames)
        << "every clip of a batch needs the same number of frames and has_pose flags";
  }
  return frames;
}

double CameraCentreSpread(const ClipCameras& clip) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int count = 0;
  for (size_t i = 0; i < clip.world_from_cam.size(); ++i) {
    if (!clip.has_pose[i]) continue;
    centroid += clip.world_from_cam[i].translation();
    ++count;
  }
  if (count == 0) return 0.0;
  centroid /= count;
  double spread = 0.0;
  for (size_t i = 0; i < clip.world_from_cam.size(); ++i) {
    if (clip.has_pose[i]) spread += (clip.world_from_cam[i].translation() - centroid).norm();
  }
  return spread / count;
}

}  // namespace

std::vector<double> SceneScales(const torch::Tensor& depth, const torch::Tensor& mask,
                                const std::vector<ClipCameras>& clips, SceneScaleSource source) {
  const int64_t batch = static_cast<int64_t>(clips.size());
  std::vector<double> scales(batch, 0.0);
  if (depth.defined()) {
    RRR_CHECK(depth.dim() == 4 && depth.size(0) == batch) << "depth must be (B,S,H,W), got " << depth.sizes();
    const torch::Tensor medians =
        MaskedMedian(depth.to(torch::kDouble).flatten(0, 1), mask.to(torch::kBool).flatten(0, 1))
            .reshape({batch, depth.size(1)});
    for (int64_t b = 0; b < batch; ++b) {
      double sum = 0.0;
      int count = 0;
      for (int64_t f = 0; f < depth.size(1); ++f) {
        const double m = medians[b][f].item<double>();
        if (std::isfinite(m) && m > 0.0) {
          sum += m;
          ++count;
          if (source == SceneScaleSource::kFirstFrame) break;
        }
      }
      if (count > 0) scales[b] = sum / count;
    }
  }
  for (int64_t b = 0; b < batch; ++b) {
    if (scales[b] > 0.0) continue;
    const double spread = CameraCentreSpread(clips[b]);
    scales[b] = spread > 0.0 ? spread : 1.0;
  }
  return scales;
}

RelativePoseTargets MakeRelativePoseTargets(const std::vector<ClipCameras>& clips,
                                            const std::vector<double>& scene_scale, torch::Dtype dtype) {
  const int64_t frames = CheckedFrameCount(clips);
  const int64_t batch = static_cast<int64_t>(clips.size());
  RRR_CHECK(static_cast<int64_t>(scene_scale.size()) == batch) << "one scene scale per clip";
  torch::Tensor rel_t = torch::zeros({batch, frames, frames, 3}, torch::kDouble);
  torch::Tensor rel_q = torch::zeros({batch, frames, frames, 4}, torch::kDouble);
  torch::Tensor valid = torch::zeros({batch, frames, frames}, torch::kBool);
  auto t_acc = rel_t.accessor<double, 4>();
  auto q_acc = rel_q.accessor<double, 4>();
  auto v_acc = valid.accessor<bool, 3>();
  for (int64_t b = 0; b < batch; ++b) {
    RRR_CHECK(scene_scale[b] > 0.0) << "scene scale must be positive";
    const ClipCameras& clip = clips[b];
    for (int64_t i = 0; i < frames; ++i) {
      for (int64_t j = 0; j < frames; ++j) {
        if (!clip.has_pose[i] || !clip.has_pose[j]) continue;
        // w2c_j * c2w_i: camera-i coordinates -> camera-j coordinates.
        const Rigid3 rel = clip.world_from_cam[j].Inverse() * clip.world_from_cam[i];
        const Eigen::Vector4d q = QuaternionToXyzw(QuaternionFromMatrix(rel.rotation()));
        for (int k = 0; k < 3; ++k) t_acc[b][i][j][k] = rel.translation()[k] / scene_scale[b];
        for (int k = 0; k < 4; ++k) q_acc[b][i][j][k] = q[k];
        v_acc[b][i][j] = true;
      }
    }
  }
  return {rel_t.to(dtype), rel_q.to(dtype), valid};
}

torch::Tensor MakeFovTargets(const std::vector<ClipCameras>& clips, torch::Dtype dtype) {
  const int64_t frames = CheckedFrameCount(clips);
  torch::Tensor fov = torch::zeros({static_cast<int64_t>(clips.size()), frames, 2}, torch::kDouble);
  auto acc = fov.accessor<double, 3>();
  for (size_t b = 0; b < clips.size(); ++b) {
    const ClipCameras& clip = clips[b];
    RRR_CHECK(static_cast<int64_t>(clip.intrinsics.size()) == frames && clip.image_height > 0 && clip.image_width > 0)
        << "fov targets need intrinsics for every frame and the image size";
    for (int64_t f = 0; f < frames; ++f) {
      acc[b][f][0] = 2.0 * std::atan(0.5 * clip.image_height / clip.intrinsics[f].fy);
      acc[b][f][1] = 2.0 * std::atan(0.5 * clip.image_width / clip.intrinsics[f].fx);
    }
  }
  return fov.to(dtype);
}

torch::Tensor MakeAbsolutePoseTargets(const std::vector<ClipCameras>& clips, const std::vector<double>& scene_scale,
                                      torch::Dtype dtype) {
  const int64_t frames = CheckedFrameCount(clips);
  const torch::Tensor fov = MakeFovTargets(clips, torch::kDouble);
  torch::Tensor enc = torch::zeros({static_cast<int64_t>(clips.size()), frames, 9}, torch::kDouble);
  auto acc = enc.accessor<double, 3>();
  auto fov_acc = fov.accessor<double, 3>();
  for (size_t b = 0; b < clips.size(); ++b) {
    const ClipCameras& clip = clips[b];
    RRR_CHECK(clip.has_pose[0]) << "stage-1 targets need a pose for the first frame";
    for (int64_t f = 0; f < frames; ++f) {
      if (!clip.has_pose[f]) continue;
      // DA3's camera decoder encodes c2w: camera f's pose in the first camera's frame, w2c_0 * c2w_f.
      const Rigid3 pose = clip.world_from_cam[0].Inverse() * clip.world_from_cam[f];
      const Eigen::Vector4d q = QuaternionToXyzw(QuaternionFromMatrix(pose.rotation()));
      for (int k = 0; k < 3; ++k) acc[b][f][k] = pose.translation()[k] / scene_scale[b];
      for (int k = 0; k < 4; ++k) acc[b][f][3 + k] = q[k];
      acc[b][f][7] = fov_acc[b][f][0];
      acc[b][f][8] = fov_acc[b][f][1];
    }
  }
  return enc.to(dtype);
}

torch::Tensor PoseValidity(const std::vector<ClipCameras>& clips) {
  const int64_t frames = CheckedFrameCount(clips);
  torch::Tensor valid = torch::zeros({static_cast<int64_t>(clips.size()), frames}, torch::kBool);
  auto acc = valid.accessor<bool, 2>();
  for (size_t b = 0; b < clips.size(); ++b) {
    for (int64_t f = 0; f < frames; ++f) acc[b][f] = clips[b].has_pose[f];
  }
  return valid;
}

}  // namespace rrr
