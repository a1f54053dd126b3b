// data_loaders/readers/pytorch3d_annotations: the frame_annotations.jgz records of CO3Dv2 and
// Dynamic Replica (gzipped JSON lists of PyTorch3D-style frame annotations), parsed and validated.
//
// Each record (CO3D's types.FrameAnnotation; Dynamic Replica adds camera_name):
//   sequence_name, frame_number, frame_timestamp,
//   image {path, size [H, W]}, depth {path, scale_adjustment, mask_path}, mask {path},
//   viewpoint {R 3x3 (nested rows), T 3, focal_length 2, principal_point 2, intrinsics_format}
// Paths are relative to a dataset folder (the root for CO3D, the split folder for Dynamic Replica).
// The camera conversion itself (row-vector R, T and NDC intrinsics -> OpenCV) is
// WorldFromCamFromPyTorch3D / IntrinsicsFromPyTorch3DNdc in data_loaders/conversions.h.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "data_loaders/sequence.h"

namespace rrr {

struct PyTorch3DFrameAnnotation {
  std::string sequence_name;
  std::string camera_name;  // Dynamic Replica: "left" / "right"; empty for CO3D
  long long frame_number = 0;
  double timestamp = 0.0;
  std::string image_path;
  int width = 0, height = 0;  // from image.size = [H, W]
  std::string depth_path;     // empty when the record has no depth
  double depth_scale = 1.0;   // depth.scale_adjustment
  std::string depth_mask_path;
  std::string mask_path;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  Eigen::Vector2d focal_length = Eigen::Vector2d::Ones();
  Eigen::Vector2d principal_point = Eigen::Vector2d::Zero();
  std::string intrinsics_format = "ndc_norm_image_bounds";  // PyTorch3D's default when absent
};

// Reads and validates a (gzipped, when the name ends in .jgz or .gz) annotation file. InputError
// naming the file and the record index / key for a malformed record.
std::vector<PyTorch3DFrameAnnotation> ReadPyTorch3DFrameAnnotations(const std::string& path);

// A sequence from its annotation records, sorted by frame number; `base` is the folder the
// annotation paths are relative to, `source` names the annotation file in errors. Pose and
// intrinsics are converted with WorldFromCamFromPyTorch3D / IntrinsicsFromPyTorch3DNdc; depth is
// read with DepthFromFloat16Bits times scale_adjustment and zeroed where the depth mask is 0;
// a depth map of another size than the image is resized to it (nearest neighbour).
SequencePtr MakePyTorch3DSequence(const std::string& dataset, const std::string& name, const std::string& base,
                                  std::vector<PyTorch3DFrameAnnotation> frames, bool metric, bool dynamic,
                                  const std::string& source);

}  // namespace rrr
