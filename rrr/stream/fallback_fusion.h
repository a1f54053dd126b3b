// rrr/stream/fallback_fusion: the arithmetic of the official fallback acceptance (segment.scale
// "depth_ransac", docs/streaming.md "Segment resets"; docs/r3_official.md b.3), torch-free:
//   * the depth scale of a new segment: a one-parameter RANSAC fit old_depth = s * new_depth over
//     the bridge frames' pixels (single-pixel hypotheses, inliers |log(ratio / s)| < 0.2, least-
//     squares refit on the best hypothesis' inliers, pixels filtered by the replay's confidence);
//   * the pose scale: the weighted median of old / new pairwise distances of the bridge frames'
//     cam_from_world translations, weighted by the product of the two frames' scores;
//   * how the two are combined, and when a (drought) replay counts as an improvement;
//   * the blends of a bridge frame's old and replayed motion (pose) and depth.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "rrr/geometry/rigid3.h"

namespace rrr {

// One bridge frame's depth before (old, from its own streaming step) and after (new, from the
// replay) the reset; H*W values each, `new_confidence` may be null (no filtering).
struct DepthScalePair {
  const float* old_depth = nullptr;
  const float* new_depth = nullptr;
  const float* new_confidence = nullptr;
  std::size_t pixels = 0;
};

struct DepthScaleOptions {
  double confidence_threshold = 1.05;  // keep pixels whose replayed depth confidence exceeds this
  int iterations = 200;                // hypotheses (a random permutation when there are fewer pixels)
  double inlier_log_ratio = 0.2;       // inlier: |log(ratio / s)| below this
};

struct DepthScaleEstimate {
  double scale = 1.0;             // 1.0 when there are too few pixels (as the official code returns)
  std::int64_t pixels = 0;        // pixels that entered the fit
  std::int64_t best_inliers = 0;  // inliers of the winning hypothesis
  int hypotheses = 0;             // hypotheses drawn
  // True when every pixel is an inlier of every hypothesis drawn: then the first hypothesis wins
  // and the refit covers all pixels, so the estimate does not depend on which pixels were drawn.
  bool independent_of_draws = false;
};

// Hypotheses are drawn from `random` (mt19937_64 with a portable bounded draw, so a seed gives the
// same draws on every platform). The official code draws from torch's global generator, unseeded.
DepthScaleEstimate EstimateDepthScaleRansac(const std::vector<DepthScalePair>& pairs, const DepthScaleOptions& options,
                                            std::mt19937_64& random);

// The lower weighted median of (value, weight) pairs: after sorting by value, the first value whose
// cumulative weight reaches half of the total. Empty input: NaN.
double WeightedMedian(std::vector<std::pair<double, double>> value_weight);

// Weighted median of old / new pairwise distances of translations (pairs with a distance below
// 1e-4 skipped), weights score_i * score_j; 1.0 when fewer than two pairs remain.
double PoseDistanceScale(const std::vector<Eigen::Vector3d>& old_translations,
                         const std::vector<Eigen::Vector3d>& new_translations, const std::vector<double>& scores);

// The official resolution: the depth scale when the pose scale is exactly 1 (its "no estimate")
// or the two differ by more than 1.25x, else their geometric mean; the pose scale when there is no
// usable depth scale.
double ResolveFallbackScale(double pose_scale, std::optional<double> depth_scale);

// A drought replay is accepted only when the mean bridge score does not drop and the last bridge
// frame's score does not drop (forced resets skip this).
bool FallbackImprovesBridgeScores(const std::vector<double>& old_scores, const std::vector<double>& new_scores);

// Convex blend weights max(old, 0) / max(old + new, 1e-6) and max(new, 0) / (same).
std::pair<double, double> FallbackBlendWeights(double old_value, double new_value);

// One relative motion to blend: the pose and the norm of the raw quaternion it came from (the
// official code averages the network's unnormalised quaternions; identity: 1).
struct BlendMotion {
  Rigid3 target_from_reference;
  double quaternion_norm = 1.0;
};

// The bridge frame's fused cam_from_world: the blend (weights from the old and replayed scores) of
// its old motion from the reference and the replayed one with its translation times `scale`
// (translation averaged linearly; the raw quaternions sign-aligned to the old one, averaged and
// normalised), applied to the reference's old pose.
Rigid3 FuseBridgePose(const Rigid3& old_reference_cam_from_world, const BlendMotion& old_motion,
                      const BlendMotion& new_motion, double old_score, double new_score, double scale);

// The bridge frame's fused depth in the new segment's raw scale: per pixel, old / scale and new
// blended with the confidence weights; the confidence becomes old + new. `old_confidence` empty:
// the new depth and confidence are kept.
void FuseBridgeDepth(const std::vector<float>& old_depth, const std::vector<float>& old_confidence,
                     const std::vector<float>& new_depth, const std::vector<float>& new_confidence, double scale,
                     std::vector<float>& fused_depth, std::vector<float>& fused_confidence);

}  // namespace rrr
