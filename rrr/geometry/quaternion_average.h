// rrr/geometry/quaternion_average: weighted averaging of rotations.
//
// q and -q are the same rotation, so quaternions are sign-aligned to a reference before a
// weighted sum; without that, the average of a rotation and its sign-flipped copy is zero.
#pragma once

#include <vector>

#include <Eigen/Geometry>

namespace rrr {

// normalize(sum_i w_i * s_i q_i) with s_i = sign(<q_i, q_reference>), reference = the
// quaternion at reference_index (the official R^3 rule aligns to the first candidate).
// Weights must be non-negative with a positive sum. Accurate when the rotations are close
// (the chordal L2 mean); see AverageQuaternionsMarkley for widely spread inputs.
Eigen::Quaterniond AverageQuaternions(const std::vector<Eigen::Quaterniond>& quaternions,
                                      const std::vector<double>& weights, std::size_t reference_index = 0);

// Markley et al. (2007): the eigenvector of sum_i w_i q_i q_i^T with the largest eigenvalue.
// Sign-invariant by construction; the result's sign is chosen to agree with quaternions[0].
Eigen::Quaterniond AverageQuaternionsMarkley(const std::vector<Eigen::Quaterniond>& quaternions,
                                             const std::vector<double>& weights);

}  // namespace rrr
