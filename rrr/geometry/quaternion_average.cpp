#include "rrr/geometry/quaternion_average.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "rrr/core/error.h"

namespace rrr {
namespace {
void CheckInputs(const std::vector<Eigen::Quaterniond>& quaternions, const std::vector<double>& weights) {
  if (quaternions.empty()) throw InputError("quaternion average", "", "no quaternions", "at least one");
  if (quaternions.size() != weights.size()) {
    throw InputError("quaternion average", "", "weights and quaternions differ in count", "one weight per quaternion");
  }
  double total = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0.0) || !std::isfinite(weights[i])) {
      throw InputError("quaternion average", "weight " + std::to_string(i), "negative or not finite",
                       "a finite weight >= 0");
    }
    total += weights[i];
  }
  if (!(total > 0.0)) throw InputError("quaternion average", "", "weights sum to zero", "a positive sum");
}
}  // namespace

Eigen::Quaterniond AverageQuaternions(const std::vector<Eigen::Quaterniond>& quaternions,
                                      const std::vector<double>& weights, std::size_t reference_index) {
  CheckInputs(quaternions, weights);
  RRR_CHECK(reference_index < quaternions.size());
  const Eigen::Vector4d reference = quaternions[reference_index].coeffs();
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < quaternions.size(); ++i) {
    const Eigen::Vector4d q = quaternions[i].coeffs();
    sum += weights[i] * (q.dot(reference) < 0.0 ? -q : q);
  }
  const double norm = sum.norm();
  RRR_CHECK(norm > 0.0) << "quaternion average has zero norm";
  sum /= norm;
  return Eigen::Quaterniond(sum[3], sum[0], sum[1], sum[2]);
}

Eigen::Quaterniond AverageQuaternionsMarkley(const std::vector<Eigen::Quaterniond>& quaternions,
                                             const std::vector<double>& weights) {
  CheckInputs(quaternions, weights);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < quaternions.size(); ++i) {
    const Eigen::Vector4d q = quaternions[i].coeffs().normalized();
    m += weights[i] * q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(m);
  Eigen::Vector4d best = solver.eigenvectors().col(3);  // eigenvalues ascend
  if (best.dot(quaternions[0].coeffs()) < 0.0) best = -best;
  return Eigen::Quaterniond(best[3], best[0], best[1], best[2]);
}

}  // namespace rrr
