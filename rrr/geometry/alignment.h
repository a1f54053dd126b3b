// rrr/geometry/alignment: Umeyama least-squares alignment of two point sets.
//
// Finds the similarity (or rigid transform) minimising sum ||target_i - (s R source_i + t)||^2
// exactly as evo's umeyama_alignment does: 1/N-normalised covariance, SVD, the reflection
// fix S = diag(1, 1, -1) when det(U) det(V) < 0, s = trace(D S) / sigma_source. Degenerate
// input (fewer than two singular values above machine epsilon, e.g. all points collinear or
// coincident) is an error, as in evo, rather than a silently wrong transform.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "rrr/geometry/rigid3.h"

namespace rrr {

enum class AlignmentMode { kSim3, kSE3, kNone };

// "sim3", "se3", "none", in enumerator order (the options' spelling: rrr/core/options.h EnumField).
const std::vector<std::string>& AlignmentModeNames();
const char* AlignmentModeName(AlignmentMode mode);

// target ~= result * source. Throws GeometryError-style InputError("alignment", ...) when
// there are fewer than 2 points (3 for kSE3/kSim3 to be well posed is not required by evo:
// it checks the covariance rank) or the covariance is degenerate.
Sim3 UmeyamaAlignment(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                      bool with_scale);

}  // namespace rrr
