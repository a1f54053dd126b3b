// tests/model/tensor_bridge_test: torch <-> Eigen conversions keep every element in place
// (row-major tensors vs column-major Eigen), and poses round-trip through Rigid3.
#include "rrr/geometry/tensor_bridge.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <Eigen/Geometry>

namespace rrr {
namespace {

TEST(TensorBridge, MatrixElementsStayInPlace) {
  const torch::Tensor t = torch::arange(12, torch::kFloat32).view({3, 4}) * 0.5;
  const Eigen::MatrixXd m = TensorToMatrix(t);
  ASSERT_EQ(m.rows(), 3);
  ASSERT_EQ(m.cols(), 4);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_EQ(m(r, c), 0.5 * (4 * r + c));
  }
  EXPECT_TRUE(torch::equal(MatrixToTensor(m), t));
  EXPECT_EQ(MatrixToTensor(m, torch::kFloat64).dtype(), torch::kFloat64);
  // Non-contiguous input (a transpose) converts by logical index.
  EXPECT_EQ(TensorToMatrix(t.t())(3, 2), 0.5 * 11);
}

TEST(TensorBridge, PosesRoundTripThroughRigid3) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Rigid3 pose(R, Eigen::Vector3d(1.5, -2, 0.25));
  const torch::Tensor t = Rigid3ToTensor({pose, Rigid3::Identity()}, torch::kFloat64);
  ASSERT_EQ(t.sizes(), (std::vector<int64_t>{2, 3, 4}));
  EXPECT_DOUBLE_EQ(t[0][1][3].item<double>(), -2.0);
  EXPECT_DOUBLE_EQ(t[0][0][1].item<double>(), R(0, 1));
  const std::vector<Rigid3> back = TensorToRigid3(t);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(back[0].rotation().isApprox(R, 1e-15));
  EXPECT_TRUE(back[0].translation().isApprox(pose.translation(), 1e-15));
  EXPECT_TRUE(back[1].rotation().isIdentity());
  // (N, 4, 4) input.
  const torch::Tensor h = torch::cat({t, torch::tensor({0., 0., 0., 1.}, torch::kFloat64).expand({2, 1, 4})}, 1);
  EXPECT_TRUE(TensorToRigid3(h)[0].rotation().isApprox(R, 1e-15));
}

}  // namespace
}  // namespace rrr
