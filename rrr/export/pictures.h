// rrr/export/pictures: pictures of a reconstruction for people to look at. Colours are viridis
// (perceptually uniform, ordered in lightness, readable by colour-blind readers and in grey).
//   depth_vis/NNNNNN.png  inverse depth, linear between the frame's 2nd and 98th percentile of the
//                         valid pixels' inverse depth: near is bright (yellow), far dark; invalid black
//   conf_vis/NNNNNN.png   log(confidence), linear from 0 (confidence 1, DualDPT's minimum) to the
//                         frame's 98th percentile: confident is bright
//   trajectory.png        camera centres seen from above (x, z) and from the side (z, -y) in the world
//                         (first camera's) frame; keyframe admissions as green dots, frames the gate
//                         rejected as red crosses at the last accepted pose before them, and a ground
//                         truth (Sim(3)-aligned to the estimate, as rrr eval-traj aligns) in grey
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "rrr/geometry/trajectory.h"
#include "rrr/io/pil_resize.h"  // Image8

namespace rrr {

Image8 DepthPicture(const float* depth, int width, int height);
Image8 ConfidencePicture(const float* confidence, int width, int height);

struct TrajectoryPictureInput {
  std::vector<Eigen::Vector3d> centres;       // accepted frames' camera centres, in order
  std::vector<size_t> keyframes;              // indices into centres
  std::vector<size_t> rejected_after;         // per rejected frame: index of the last accepted centre
  std::vector<Eigen::Vector3d> ground_truth;  // aligned into the estimate's frame; may be empty
  std::string title;
};
Image8 TrajectoryPicture(const TrajectoryPictureInput& input);

// trajectory.png of an output folder from its trajectory.tum and keyframes.json; `ground_truth` (or
// nullptr) is associated by timestamp (the stream frame id; within 0.01) and aligned with Sim(3).
void ExportTrajectoryPicture(const std::string& out_dir, const std::string& path,
                             const Trajectory* ground_truth = nullptr);

}  // namespace rrr
