// rrr/model/pose_encoding: the official transform.py / pose_enc.py / pose_utils.py formulas in LibTorch.
#include "rrr/model/pose_encoding.h"

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

torch::Tensor QuaternionXyzwToMatrix(const torch::Tensor& q) {
  RRR_CHECK(q.size(-1) == 4) << "quaternion tensor of shape " << q.sizes();
  const torch::Tensor i = q.select(-1, 0), j = q.select(-1, 1), k = q.select(-1, 2), r = q.select(-1, 3);
  // Python's `2.0 / t` is reciprocal(t) * 2.0.
  const torch::Tensor two_s = torch::reciprocal((q * q).sum(-1)) * 2.0;
  torch::Tensor o = torch::stack({1 - two_s * (j * j + k * k), two_s * (i * j - k * r), two_s * (i * k + j * r),
                                  two_s * (i * j + k * r), 1 - two_s * (i * i + k * k), two_s * (j * k - i * r),
                                  two_s * (i * k - j * r), two_s * (j * k + i * r), 1 - two_s * (i * i + j * j)},
                                 -1);
  std::vector<int64_t> shape = q.sizes().vec();
  shape.pop_back();
  shape.push_back(3);
  shape.push_back(3);
  return o.reshape(shape);
}

torch::Tensor MatrixToQuaternionXyzw(const torch::Tensor& R) {
  RRR_CHECK(R.dim() >= 2 && R.size(-1) == 3 && R.size(-2) == 3) << "rotation tensor of shape " << R.sizes();
  std::vector<int64_t> batch = R.sizes().vec();
  batch.resize(batch.size() - 2);
  std::vector<int64_t> flat_shape = batch;
  flat_shape.push_back(9);
  const torch::Tensor m = R.reshape(flat_shape);
  auto e = [&](int idx) { return m.select(-1, idx); };
  const torch::Tensor m00 = e(0), m01 = e(1), m02 = e(2), m10 = e(3), m11 = e(4), m12 = e(5), m20 = e(6), m21 = e(7),
                      m22 = e(8);
  const torch::Tensor x =
      torch::stack({1.0 + m00 + m11 + m22, 1.0 + m00 - m11 - m22, 1.0 - m00 + m11 - m22, 1.0 - m00 - m11 + m22}, -1);
  // _sqrt_positive_part (no-grad branch): where(x > 0, sqrt(x), 0).
  const torch::Tensor q_abs = torch::where(x > 0, torch::sqrt(x), torch::zeros_like(x));
  const torch::Tensor qa0 = q_abs.select(-1, 0), qa1 = q_abs.select(-1, 1), qa2 = q_abs.select(-1, 2),
                      qa3 = q_abs.select(-1, 3);
  const torch::Tensor by_rijk = torch::stack({torch::stack({qa0.pow(2), m21 - m12, m02 - m20, m10 - m01}, -1),
                                              torch::stack({m21 - m12, qa1.pow(2), m10 + m01, m02 + m20}, -1),
                                              torch::stack({m02 - m20, m10 + m01, qa2.pow(2), m12 + m21}, -1),
                                              torch::stack({m10 - m01, m20 + m02, m21 + m12, qa3.pow(2)}, -1)},
                                             -2);
  const torch::Tensor floor = torch::scalar_tensor(0.1, q_abs.options());
  const torch::Tensor candidates = by_rijk / (2.0 * torch::maximum(q_abs.unsqueeze(-1), floor));
  // Pick the candidate row of the largest q_abs (first one on ties, like argmax + one_hot).
  const torch::Tensor best = q_abs.argmax(-1, /*keepdim=*/true);  // (..., 1)
  std::vector<int64_t> idx_shape = best.sizes().vec();
  idx_shape.push_back(4);
  const torch::Tensor index = best.unsqueeze(-1).expand(idx_shape);
  torch::Tensor wxyz = candidates.gather(-2, index).squeeze(-2);  // (..., 4) as r, i, j, k
  const torch::Tensor xyzw = torch::cat({wxyz.slice(-1, 1, 4), wxyz.slice(-1, 0, 1)}, -1);
  return torch::where(xyzw.slice(-1, 3, 4) < 0, -xyzw, xyzw);
}

torch::Tensor InvertRigid(const torch::Tensor& T) {
  RRR_CHECK(T.dim() >= 2 && T.size(-1) == 4 && (T.size(-2) == 3 || T.size(-2) == 4))
      << "rigid transform tensor of shape " << T.sizes();
  const torch::Tensor R = T.slice(-2, 0, 3).slice(-1, 0, 3);
  const torch::Tensor t = T.slice(-2, 0, 3).slice(-1, 3, 4);
  const torch::Tensor Rt = R.transpose(-1, -2);
  torch::Tensor top = torch::cat({Rt, torch::matmul(-Rt, t)}, -1);
  if (T.size(-2) == 3) return top;
  return torch::cat({top, T.slice(-2, 3, 4)}, -2);
}

torch::Tensor FovToFocal(const torch::Tensor& fov_hw, int64_t image_h, int64_t image_w) {
  RRR_CHECK(fov_hw.size(-1) == 2) << "fov tensor of shape " << fov_hw.sizes();
  // (H/2.0) / clamp(tan(fov/2.0), 1e-6), where Python's scalar / tensor is reciprocal(t) * scalar.
  const torch::Tensor fy =
      torch::reciprocal(torch::clamp_min(torch::tan(fov_hw.select(-1, 0) / 2.0), 1e-6)) * (image_h / 2.0);
  const torch::Tensor fx =
      torch::reciprocal(torch::clamp_min(torch::tan(fov_hw.select(-1, 1) / 2.0), 1e-6)) * (image_w / 2.0);
  return torch::stack({fx, fy}, -1);
}

PoseEncodingCameras PoseEncodingToCameras(const torch::Tensor& pose_enc, int64_t image_h, int64_t image_w) {
  RRR_CHECK(pose_enc.size(-1) == 9) << "pose encoding of shape " << pose_enc.sizes();
  PoseEncodingCameras out;
  const torch::Tensor R = QuaternionXyzwToMatrix(pose_enc.slice(-1, 3, 7));
  out.rigid = torch::cat({R, pose_enc.slice(-1, 0, 3).unsqueeze(-1)}, -1);
  const torch::Tensor focal = FovToFocal(pose_enc.slice(-1, 7, 9), image_h, image_w);
  std::vector<int64_t> shape = pose_enc.sizes().vec();
  shape.pop_back();
  shape.push_back(3);
  shape.push_back(3);
  torch::Tensor K = torch::zeros(shape, pose_enc.options());
  K.select(-1, 0).select(-1, 0).copy_(focal.select(-1, 0));
  K.select(-1, 1).select(-1, 1).copy_(focal.select(-1, 1));
  K.select(-1, 2).select(-1, 0).fill_(image_w / 2.0);
  K.select(-1, 2).select(-1, 1).fill_(image_h / 2.0);
  K.select(-1, 2).select(-1, 2).fill_(1.0);
  out.intrinsics = K;
  return out;
}

DecodedCameras DecodeCameraPoseEncoding(const torch::Tensor& pose_enc, int64_t image_h, int64_t image_w) {
  PoseEncodingCameras c2w = PoseEncodingToCameras(pose_enc, image_h, image_w);
  return {InvertRigid(c2w.rigid), c2w.intrinsics};
}

torch::Tensor CamerasToPoseEncoding(const torch::Tensor& rigid, const torch::Tensor& intrinsics, int64_t image_h,
                                    int64_t image_w) {
  const torch::Tensor R = rigid.slice(-2, 0, 3).slice(-1, 0, 3);
  const torch::Tensor t = rigid.slice(-2, 0, 3).select(-1, 3);
  const torch::Tensor quat = MatrixToQuaternionXyzw(R);
  // 2 * atan((H/2) / f): Python's scalar / tensor is reciprocal(f) * scalar.
  const torch::Tensor fov_h =
      2 * torch::atan(torch::reciprocal(intrinsics.select(-1, 1).select(-1, 1)) * (image_h / 2.0));
  const torch::Tensor fov_w =
      2 * torch::atan(torch::reciprocal(intrinsics.select(-1, 0).select(-1, 0)) * (image_w / 2.0));
  return torch::cat({t, quat, fov_h.unsqueeze(-1), fov_w.unsqueeze(-1)}, -1).to(torch::kFloat32);
}

torch::Tensor ComposeRelativePose(const torch::Tensor& rel_pose_enc, const torch::Tensor& abs_pose_enc) {
  const torch::Tensor rel_rot = QuaternionXyzwToMatrix(rel_pose_enc.slice(-1, 3, 7));
  const torch::Tensor abs_rot = QuaternionXyzwToMatrix(abs_pose_enc.slice(-1, 3, 7));
  const torch::Tensor abs_trans = abs_pose_enc.slice(-1, 0, 3).unsqueeze(-1);
  const torch::Tensor out_rot = torch::matmul(rel_rot, abs_rot);
  const torch::Tensor out_trans = torch::matmul(rel_rot, abs_trans).squeeze(-1) + rel_pose_enc.slice(-1, 0, 3);
  return torch::cat({out_trans, MatrixToQuaternionXyzw(out_rot), rel_pose_enc.slice(-1, 7, 9)}, -1);
}

torch::Tensor RelativePoseFromAbsolute(const torch::Tensor& ref_pose_enc, const torch::Tensor& target_pose_enc) {
  auto to_hmat = [](const torch::Tensor& enc) {
    const torch::Tensor R = QuaternionXyzwToMatrix(enc.slice(-1, 3, 7));
    const torch::Tensor top = torch::cat({R, enc.slice(-1, 0, 3).unsqueeze(-1)}, -1);
    std::vector<int64_t> shape = top.sizes().vec();
    shape[shape.size() - 2] = 1;
    torch::Tensor bottom = torch::zeros(shape, top.options());
    bottom.select(-1, 3).fill_(1.0);
    return torch::cat({top, bottom}, -2);
  };
  const torch::Tensor rel = torch::matmul(to_hmat(target_pose_enc), InvertRigid(to_hmat(ref_pose_enc)));
  const torch::Tensor R = rel.slice(-2, 0, 3).slice(-1, 0, 3);
  const torch::Tensor t = rel.slice(-2, 0, 3).select(-1, 3);
  return torch::cat({t, MatrixToQuaternionXyzw(R), target_pose_enc.slice(-1, 7, 9)}, -1);
}

}  // namespace rrr
