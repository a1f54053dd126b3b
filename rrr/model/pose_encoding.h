// rrr/model/pose_encoding: DA3 / R^3 9-d pose encodings <-> camera matrices, in torch (float32).
//
// A pose encoding is [t(3), q(4, xyzw = Hamilton, scalar last), fov_h, fov_w] (radians). What
// [R(q) | t] means depends on where it comes from, so every function says it:
//  * the DA3 camera decoder's pose_enc is camera-to-world (c2w); its `extrinsics` output is the
//    inverse, world-to-camera (w2c, OpenCV axes);
//  * R^3's absolute / relative encodings are world-to-camera, and an edge i -> j maps camera-i
//    coordinates to camera-j coordinates: T_rel = w2c_j * c2w_i, so T_j = T_rel * T_i.
// Intrinsics are pixels: fx = (W/2)/tan(fov_w/2), fy = (H/2)/tan(fov_h/2) (tan clamped >= 1e-6),
// cx = W/2, cy = H/2. Every formula is the official code's, operation for operation, so results
// agree with it to float rounding. The double-precision Eigen geometry lives in rrr/geometry;
// this file is the float32 tensor side used inside the network.
#pragma once

#include <torch/types.h>

namespace rrr {

// (..., 4) xyzw -> (..., 3, 3); divides by |q|^2, so q need not be normalised.
torch::Tensor QuaternionXyzwToMatrix(const torch::Tensor& q);
// (..., 3, 3) -> (..., 4) xyzw with w >= 0 (PyTorch3D's robust branch selection, as DA3 / R^3 do).
torch::Tensor MatrixToQuaternionXyzw(const torch::Tensor& R);

// (..., 3, 4) or (..., 4, 4) rigid [R | t] -> its inverse [R^T | -R^T t], same shape.
torch::Tensor InvertRigid(const torch::Tensor& T);

// (..., 2) [fov_h, fov_w] -> (..., 2) [fx, fy] in pixels for an image_h x image_w image.
torch::Tensor FovToFocal(const torch::Tensor& fov_hw, int64_t image_h, int64_t image_w);

struct PoseEncodingCameras {
  torch::Tensor rigid;       // (..., 3, 4) [R(q) | t], in the frame convention of the encoding
  torch::Tensor intrinsics;  // (..., 3, 3) pixels
};
// pose_encoding_to_extri_intri: (..., 9) -> [R(q) | t] and K.
PoseEncodingCameras PoseEncodingToCameras(const torch::Tensor& pose_enc, int64_t image_h, int64_t image_w);

struct DecodedCameras {
  torch::Tensor cam_from_world;  // (..., 3, 4) w2c, OpenCV axes (DA3's `extrinsics` output)
  torch::Tensor intrinsics;      // (..., 3, 3) pixels
};
// The DA3 decoder's c2w pose_enc -> w2c extrinsics and intrinsics, as DepthAnything3Net does it.
DecodedCameras DecodeCameraPoseEncoding(const torch::Tensor& pose_enc, int64_t image_h, int64_t image_w);

// extri_intri_to_pose_encoding: (..., 3|4, 4) [R | t] and (..., 3, 3) K -> (..., 9) [t, q, fov_h, fov_w]
// (the camera encoder's input, fed with c2w).
torch::Tensor CamerasToPoseEncoding(const torch::Tensor& rigid, const torch::Tensor& intrinsics, int64_t image_h,
                                    int64_t image_w);

// R^3 compose_relative_pose: the w2c pose of j from edge i -> j and the w2c pose of i:
// R_j = R_rel R_i, t_j = R_rel t_i + t_rel; the fov is the edge's (that of j). (..., 9) each.
torch::Tensor ComposeRelativePose(const torch::Tensor& rel_pose_enc, const torch::Tensor& abs_pose_enc);
// R^3 relative_pose_from_absolute_pose: the edge ref -> target (w2c encodings): target * ref^-1,
// with the target's fov.
torch::Tensor RelativePoseFromAbsolute(const torch::Tensor& ref_pose_enc, const torch::Tensor& target_pose_enc);

}  // namespace rrr
