#include "rrr/geometry/alignment.h"

#include <Eigen/SVD>
#include <limits>
#include <string>

#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"

namespace rrr {

const std::vector<std::string>& AlignmentModeNames() {
  static const std::vector<std::string> names = {"sim3", "se3", "none"};
  return names;
}

const char* AlignmentModeName(AlignmentMode mode) { return EnumName(mode, AlignmentModeNames()).c_str(); }

Sim3 UmeyamaAlignment(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                      bool with_scale) {
  if (source.size() != target.size()) {
    throw InputError(
        "alignment", "",
        "point sets differ in size (" + std::to_string(source.size()) + " vs " + std::to_string(target.size()) + ")",
        "two sets of equal size");
  }
  const std::size_t n = source.size();
  if (n < 2) {
    throw InputError("alignment", "", "only " + std::to_string(n) + " point pair(s)",
                     "at least 2 (3 non-collinear for a unique rotation)");
  }
  Eigen::Vector3d mean_x = Eigen::Vector3d::Zero(), mean_y = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (!source[i].allFinite() || !target[i].allFinite()) {
      throw InputError("alignment", "point " + std::to_string(i), "not finite", "finite coordinates");
    }
    mean_x += source[i];
    mean_y += target[i];
  }
  mean_x /= static_cast<double>(n);
  mean_y /= static_cast<double>(n);

  double sigma_x = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d dx = source[i] - mean_x;
    sigma_x += dx.squaredNorm();
    covariance += (target[i] - mean_y) * dx.transpose();
  }
  sigma_x /= static_cast<double>(n);
  covariance /= static_cast<double>(n);

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < 3; ++i) rank += d[i] > std::numeric_limits<double>::epsilon() ? 1 : 0;
  if (rank < 2) {
    throw InputError("alignment", "", "degenerate covariance rank " + std::to_string(rank),
                     "positions spanning at least a line with spread (not all coincident or collinear)");
  }
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2, 2) = -1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * s * svd.matrixV().transpose();
  const double scale = with_scale ? (d.asDiagonal() * s).trace() / sigma_x : 1.0;
  const Eigen::Vector3d translation = mean_y - scale * (rotation * mean_x);
  return Sim3(scale, rotation, translation);
}

}  // namespace rrr
