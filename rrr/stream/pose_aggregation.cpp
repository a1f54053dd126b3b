#include "rrr/stream/pose_aggregation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "rrr/core/error.h"
#include "rrr/geometry/quaternion_average.h"

namespace rrr {

Rigid3 ComposeCandidate(const PoseCandidate& candidate, double scale_factor) {
  const Rigid3& e = candidate.edge.target_from_reference;
  const Rigid3 scaled(e.rotation(), scale_factor * e.translation());
  return scaled * candidate.reference_cam_from_world;
}

std::vector<std::size_t> SelectTopK(const std::vector<PoseCandidate>& candidates, const AggregationOptions& options) {
  std::vector<double> rank(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    rank[i] = options.rank_by == ReferenceRanking::kLogit ? AveragedLogit(candidates[i].edge)
                                                          : AveragedConfidence(candidates[i].edge);
  }
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rank[a] > rank[b]; });
  if (options.top_k > 0) order.resize(std::min<std::size_t>(order.size(), static_cast<std::size_t>(options.top_k)));
  std::sort(order.begin(), order.end());
  return order;
}

std::vector<double> Softmax(const std::vector<double>& scores) {
  RRR_CHECK(!scores.empty());
  const double top = *std::max_element(scores.begin(), scores.end());
  std::vector<double> w(scores.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < scores.size(); ++i) sum += (w[i] = std::exp(scores[i] - top));
  for (double& x : w) x /= sum;
  return w;
}

AggregatedPose AggregatePose(const std::vector<PoseCandidate>& candidates, double scale_factor,
                             const AggregationOptions& options) {
  if (candidates.empty()) throw InputError("aggregation", "", "no reference edges", "at least one edge");
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const PairEdge& e = candidates[i].edge;
    if (!std::isfinite(e.rotation_logit) || !std::isfinite(e.translation_logit) ||
        !e.target_from_reference.AllFinite()) {
      throw InputError("aggregation", "edge from frame " + std::to_string(e.reference), "not finite",
                       "finite logits and pose");
    }
  }
  AggregatedPose out;
  out.kept = SelectTopK(candidates, options);
  const bool use_logits = options.weights == FusionWeights::kSoftmaxLogit;
  std::vector<double> sr, st;
  std::vector<Rigid3> proposals;
  for (std::size_t k : out.kept) {
    const PairEdge& e = candidates[k].edge;
    sr.push_back(use_logits ? e.rotation_logit : Softplus(e.rotation_logit));
    st.push_back(use_logits ? e.translation_logit : Softplus(e.translation_logit));
    proposals.push_back(ComposeCandidate(candidates[k], scale_factor));
  }
  out.rotation_weights = Softmax(sr);
  out.translation_weights = Softmax(st);

  std::vector<Eigen::Quaterniond> quaternions;
  for (const Rigid3& p : proposals) quaternions.push_back(p.quaternion());
  const Eigen::Matrix3d rotation =
      AverageQuaternions(quaternions, out.rotation_weights, 0).normalized().toRotationMatrix();
  Eigen::Vector3d fused = Eigen::Vector3d::Zero();
  const bool centres = options.fuse_translation == FusedTranslation::kCameraCenter;
  for (std::size_t k = 0; k < proposals.size(); ++k) {
    const Rigid3& p = proposals[k];
    const Eigen::Vector3d t = centres ? Eigen::Vector3d(-p.rotation().transpose() * p.translation()) : p.translation();
    fused += out.translation_weights[k] * t;
  }
  out.cam_from_world = centres ? Rigid3(rotation, -rotation * fused) : Rigid3(rotation, fused);
  return out;
}

}  // namespace rrr
