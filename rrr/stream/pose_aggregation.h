// rrr/stream/pose_aggregation: the confidence-weighted fusion of candidate poses (paper §3.2).
//
// Every reference i with a known pose proposes cam_from_world_j = E_ij * cam_from_world_i (E's
// translation multiplied by the segment's scale factor). The top-K references by averaged
// confidence are kept; rotation and translation get separate softmax weights (over softplus
// confidences, the paper, or over raw logits, the official code); quaternions are sign-aligned to
// the first kept candidate (cache order) and averaged; translations are averaged as camera centres
// (paper, c2w) or as cam_from_world translations (official pose_enc).
#pragma once

#include <vector>

#include "rrr/stream/pair_edge.h"
#include "rrr/stream/stream_options.h"

namespace rrr {

struct PoseCandidate {
  PairEdge edge;  // reference -> target
  Rigid3 reference_cam_from_world;
};

struct AggregatedPose {
  Rigid3 cam_from_world;
  std::vector<std::size_t> kept;         // indices into the candidates, in input order
  std::vector<double> rotation_weights;  // per kept candidate
  std::vector<double> translation_weights;
};

// cam_from_world of the target proposed by one reference.
Rigid3 ComposeCandidate(const PoseCandidate& candidate, double scale_factor);

// Indices of the top-K candidates by averaged confidence (descending; ties keep input order),
// returned in input order.
std::vector<std::size_t> SelectTopK(const std::vector<PoseCandidate>& candidates, const AggregationOptions& options);

// Softmax of `scores` (max-subtracted).
std::vector<double> Softmax(const std::vector<double>& scores);

// Fuses the candidates; InputError when there are none or a logit is not finite.
AggregatedPose AggregatePose(const std::vector<PoseCandidate>& candidates, double scale_factor,
                             const AggregationOptions& options);

}  // namespace rrr
