#include "rrr/stream/fallback_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "rrr/core/error.h"

namespace rrr {
namespace {

// Uniform integer in [0, n) from the generator's raw 64-bit output, by rejection (the standard
// distributions' algorithms differ between standard libraries; this does not).
std::uint64_t Draw(std::mt19937_64& random, std::uint64_t n) {
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit = max - (max % n + 1) % n;  // accept r <= limit: (limit + 1) % n == 0
  std::uint64_t r = random();
  while (r > limit) r = random();
  return r % n;
}

constexpr double kMinScale = 0.01, kMaxScale = 100.0;

}  // namespace

DepthScaleEstimate EstimateDepthScaleRansac(const std::vector<DepthScalePair>& pairs, const DepthScaleOptions& options,
                                            std::mt19937_64& random) {
  DepthScaleEstimate out;
  std::vector<float> old_values, new_values;
  for (const DepthScalePair& p : pairs) {
    RRR_CHECK(p.old_depth != nullptr && p.new_depth != nullptr) << "depth pair without depth";
    std::vector<float> o, n;
    for (std::size_t k = 0; k < p.pixels; ++k) {
      const float a = p.old_depth[k], b = p.new_depth[k];
      if (!(a > 1e-6f) || !(b > 1e-6f) || !std::isfinite(a) || !std::isfinite(b)) continue;
      if (p.new_confidence != nullptr && !(p.new_confidence[k] > options.confidence_threshold)) continue;
      o.push_back(a);
      n.push_back(b);
    }
    if (o.size() < 10) continue;  // a frame with fewer than 10 usable pixels is skipped
    old_values.insert(old_values.end(), o.begin(), o.end());
    new_values.insert(new_values.end(), n.begin(), n.end());
  }
  const std::size_t n = old_values.size();
  out.pixels = static_cast<std::int64_t>(n);
  if (n < 10) return out;

  std::vector<float> ratios(n);  // float32, as the official code divides
  for (std::size_t k = 0; k < n; ++k) ratios[k] = old_values[k] / new_values[k];
  const auto [lo, hi] = std::minmax_element(ratios.begin(), ratios.end());
  out.independent_of_draws =
      *lo >= kMinScale && *hi <= kMaxScale && std::log(static_cast<double>(*hi) / *lo) < options.inlier_log_ratio;

  std::vector<std::size_t> samples;
  if (n <= static_cast<std::size_t>(options.iterations)) {
    samples.resize(n);  // a random permutation of all pixels (Fisher-Yates)
    std::iota(samples.begin(), samples.end(), 0);
    for (std::size_t k = n - 1; k > 0; --k) std::swap(samples[k], samples[Draw(random, k + 1)]);
  } else {
    for (int k = 0; k < options.iterations; ++k) samples.push_back(Draw(random, n));
  }
  out.hypotheses = static_cast<int>(samples.size());

  double best_scale = 1.0;
  std::int64_t best_inliers = 0;
  for (std::size_t index : samples) {
    const double candidate = ratios[index];
    if (candidate < kMinScale || candidate > kMaxScale) continue;
    std::int64_t inliers = 0;
    for (float r : ratios) inliers += std::abs(std::log(std::max(r / candidate, 1e-6))) < options.inlier_log_ratio;
    if (inliers <= best_inliers) continue;
    best_inliers = inliers;
    double on = 0.0, nn = 0.0;  // least squares old = s * new over the inliers
    for (std::size_t k = 0; k < n; ++k) {
      if (std::abs(std::log(std::max(ratios[k] / candidate, 1e-6))) < options.inlier_log_ratio) {
        on += static_cast<double>(old_values[k]) * new_values[k];
        nn += static_cast<double>(new_values[k]) * new_values[k];
      }
    }
    best_scale = nn > 1e-8 ? on / nn : candidate;
  }
  out.best_inliers = best_inliers;
  out.scale = best_scale < kMinScale || best_scale > kMaxScale ? 1.0 : best_scale;
  return out;
}

double PoseDistanceScale(const std::vector<Eigen::Vector3d>& old_translations,
                         const std::vector<Eigen::Vector3d>& new_translations, const std::vector<double>& scores) {
  RRR_CHECK(old_translations.size() == new_translations.size() && scores.size() == old_translations.size());
  std::vector<std::pair<double, double>> ratios;  // (ratio, weight)
  const std::size_t n = old_translations.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d_old = (old_translations[i] - old_translations[j]).norm();
      const double d_new = (new_translations[i] - new_translations[j]).norm();
      if (d_old < 1e-4 || d_new < 1e-4) continue;
      ratios.emplace_back(d_old / d_new, scores[i] * scores[j]);
    }
  }
  if (ratios.size() < 2) return 1.0;
  return WeightedMedian(std::move(ratios));
}

double WeightedMedian(std::vector<std::pair<double, double>> value_weight) {
  if (value_weight.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& v : value_weight) total += v.second;
  double acc = 0.0;
  for (const auto& v : value_weight) {
    acc += v.second;
    if (acc >= total / 2.0) return v.first;
  }
  return value_weight.back().first;
}

double ResolveFallbackScale(double pose_scale, std::optional<double> depth_scale) {
  if (!depth_scale || !std::isfinite(*depth_scale) || *depth_scale <= 0.0) return pose_scale;
  const double d = *depth_scale;
  if (!std::isfinite(pose_scale) || pose_scale <= 0.0) return d;
  if (pose_scale == 1.0) return d;  // the pose estimator's "too few pairs" value
  const double disagreement = std::max(pose_scale, d) / std::max(std::min(pose_scale, d), 1e-8);
  return disagreement > 1.25 ? d : std::sqrt(pose_scale * d);
}

bool FallbackImprovesBridgeScores(const std::vector<double>& old_scores, const std::vector<double>& new_scores) {
  if (old_scores.empty() || old_scores.size() != new_scores.size()) return false;
  const double old_mean = std::accumulate(old_scores.begin(), old_scores.end(), 0.0) / old_scores.size();
  const double new_mean = std::accumulate(new_scores.begin(), new_scores.end(), 0.0) / new_scores.size();
  return new_mean >= old_mean && new_scores.back() >= old_scores.back();
}

std::pair<double, double> FallbackBlendWeights(double old_value, double new_value) {
  const double o = std::max(old_value, 0.0), n = std::max(new_value, 0.0);
  const double sum = std::max(o + n, 1e-6);
  return {o / sum, n / sum};
}

Rigid3 FuseBridgePose(const Rigid3& old_reference_cam_from_world, const BlendMotion& old_motion,
                      const BlendMotion& new_motion, double old_score, double new_score, double scale) {
  const auto [w_old, w_new] = FallbackBlendWeights(old_score, new_score);
  const Eigen::Vector3d t = w_old * old_motion.target_from_reference.translation() +
                            w_new * scale * new_motion.target_from_reference.translation();
  const Eigen::Vector4d q_old = old_motion.quaternion_norm * old_motion.target_from_reference.quaternion().coeffs();
  Eigen::Vector4d q_new = new_motion.quaternion_norm * new_motion.target_from_reference.quaternion().coeffs();
  if (q_new.dot(q_old) < 0.0) q_new = -q_new;
  Eigen::Vector4d q = w_old * q_old + w_new * q_new;
  q /= std::max(q.norm(), 1e-8);
  const Eigen::Quaterniond fused(q[3], q[0], q[1], q[2]);  // coeffs() order is x, y, z, w
  return Rigid3(fused.toRotationMatrix(), t) * old_reference_cam_from_world;
}

void FuseBridgeDepth(const std::vector<float>& old_depth, const std::vector<float>& old_confidence,
                     const std::vector<float>& new_depth, const std::vector<float>& new_confidence, double scale,
                     std::vector<float>& fused_depth, std::vector<float>& fused_confidence) {
  RRR_CHECK(old_depth.size() == new_depth.size() && new_confidence.size() == new_depth.size());
  if (old_confidence.empty()) {
    fused_depth = new_depth;
    fused_confidence = new_confidence;
    return;
  }
  RRR_CHECK(old_confidence.size() == old_depth.size());
  const bool divide = std::isfinite(scale) && scale > 0.0;
  fused_depth.resize(new_depth.size());
  fused_confidence.resize(new_depth.size());
  for (std::size_t k = 0; k < new_depth.size(); ++k) {
    const float old_in_new = divide ? static_cast<float>(old_depth[k] / scale) : old_depth[k];
    const auto [w_old, w_new] = FallbackBlendWeights(old_confidence[k], new_confidence[k]);
    fused_depth[k] = static_cast<float>(w_old * old_in_new + w_new * new_depth[k]);
    fused_confidence[k] = old_confidence[k] + new_confidence[k];
  }
}

}  // namespace rrr
