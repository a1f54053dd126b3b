// rrr/stream/pair_edge: one relative-pose prediction of the pair head and its confidences.
//
// Edge convention (docs/streaming.md, "Edges"): the edge reference i -> target j carries
// target_from_reference = cam_j_from_cam_i = cam_from_world_j * world_from_cam_i, the official
// T_rel = w2c_j * c2w_i, so that cam_from_world_j = target_from_reference * cam_from_world_i.
// Confidences are the head's raw logits; the confidence is softplus(logit).
#pragma once

#include <cmath>
#include <cstdint>

#include "rrr/geometry/rigid3.h"

namespace rrr {

struct PairEdge {
  int64_t reference = -1;          // frame id i (a frame of the context)
  Rigid3 target_from_reference;    // cam_j_from_cam_i, translation in the network's scale
  double rotation_logit = 0.0;     // l_R (official fc_rel_conf)
  double translation_logit = 0.0;  // l_T (official fc_rel_conf_t)
  // Norm of the head's raw (unnormalised) quaternion: the official fallback blends raw quaternions,
  // so a bridge edge's weight there scales with it (rrr/stream/fallback_fusion.h).
  double quaternion_norm = 1.0;
};

// Numerically stable softplus log(1 + exp(x)).
inline double Softplus(double x) { return x > 30.0 ? x : (x < -30.0 ? std::exp(x) : std::log1p(std::exp(x))); }

// The paper's averaged pair confidence c_bar = (c_R + c_T) / 2 with c = softplus(logit).
inline double AveragedConfidence(const PairEdge& e) {
  return 0.5 * (Softplus(e.rotation_logit) + Softplus(e.translation_logit));
}

// The official averaged logit (rel_conf = (l_R + l_T) / 2).
inline double AveragedLogit(const PairEdge& e) { return 0.5 * (e.rotation_logit + e.translation_logit); }

}  // namespace rrr
