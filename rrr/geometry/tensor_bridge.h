// rrr/geometry/tensor_bridge: the one boundary between the network's tensors (float32, torch)
// and the geometry / evaluation code (double, Eigen).
//
// Tensors are row-major; Eigen matrices here are converted element by element, so (r, c) of the
// tensor is (r, c) of the matrix whatever the storage order. Poses keep their convention: a
// (N, 3, 4) / (N, 4, 4) tensor of [R | t] becomes Rigid3(R, t) as is (name the direction at the
// call site: DA3 `extrinsics` are cam_from_world). No re-orthonormalisation is done: network
// rotations are exact to float rounding (quat -> matrix).
#pragma once

#include <torch/types.h>

#include <Eigen/Core>
#include <vector>

#include "rrr/geometry/rigid3.h"

namespace rrr {

// A 2-D tensor of any floating dtype, on any device -> double matrix.
Eigen::MatrixXd TensorToMatrix(const torch::Tensor& tensor);
// Double matrix -> 2-D CPU tensor of `dtype`.
torch::Tensor MatrixToTensor(const Eigen::MatrixXd& matrix, torch::Dtype dtype = torch::kFloat32);

// (N, 3, 4) or (N, 4, 4) [R | t] -> N rigid transforms.
std::vector<Rigid3> TensorToRigid3(const torch::Tensor& poses);
// N rigid transforms -> (N, 3, 4) CPU tensor of `dtype`.
torch::Tensor Rigid3ToTensor(const std::vector<Rigid3>& poses, torch::Dtype dtype = torch::kFloat32);

}  // namespace rrr
