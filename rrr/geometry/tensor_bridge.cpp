// rrr/geometry/tensor_bridge: torch <-> Eigen conversions.
#include "rrr/geometry/tensor_bridge.h"

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

Eigen::MatrixXd TensorToMatrix(const torch::Tensor& tensor) {
  RRR_CHECK(tensor.dim() == 2) << "expected a 2-D tensor, got " << tensor.sizes();
  const torch::Tensor t = tensor.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  const auto a = t.accessor<double, 2>();
  Eigen::MatrixXd m(t.size(0), t.size(1));
  for (int64_t r = 0; r < t.size(0); ++r) {
    for (int64_t c = 0; c < t.size(1); ++c) m(r, c) = a[r][c];
  }
  return m;
}

torch::Tensor MatrixToTensor(const Eigen::MatrixXd& matrix, torch::Dtype dtype) {
  torch::Tensor t = torch::empty({matrix.rows(), matrix.cols()}, torch::kFloat64);
  auto a = t.accessor<double, 2>();
  for (int64_t r = 0; r < matrix.rows(); ++r) {
    for (int64_t c = 0; c < matrix.cols(); ++c) a[r][c] = matrix(r, c);
  }
  return t.to(dtype);
}

std::vector<Rigid3> TensorToRigid3(const torch::Tensor& poses) {
  RRR_CHECK(poses.dim() == 3 && (poses.size(1) == 3 || poses.size(1) == 4) && poses.size(2) == 4)
      << "expected (N, 3, 4) or (N, 4, 4) poses, got " << poses.sizes();
  std::vector<Rigid3> out;
  out.reserve(poses.size(0));
  for (int64_t i = 0; i < poses.size(0); ++i) {
    const Eigen::MatrixXd m = TensorToMatrix(poses[i]);
    out.emplace_back(Eigen::Matrix3d(m.block<3, 3>(0, 0)), Eigen::Vector3d(m.block<3, 1>(0, 3)));
  }
  return out;
}

torch::Tensor Rigid3ToTensor(const std::vector<Rigid3>& poses, torch::Dtype dtype) {
  torch::Tensor out = torch::empty({static_cast<int64_t>(poses.size()), 3, 4}, dtype);
  for (size_t i = 0; i < poses.size(); ++i) {
    out[static_cast<int64_t>(i)].copy_(MatrixToTensor(poses[i].Matrix3x4(), dtype));
  }
  return out;
}

}  // namespace rrr
