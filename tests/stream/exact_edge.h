// tests/stream/exact_edge: the edge reference -> target that two ground-truth poses imply, its
// translation times the network's `scale`, with both confidence logits `logit`.
#pragma once

#include <cstdint>

#include "rrr/geometry/rigid3.h"
#include "rrr/stream/pair_edge.h"

namespace rrr {

inline PairEdge EdgeBetweenPoses(int64_t reference, const Rigid3& reference_cam_from_world,
                                 const Rigid3& target_cam_from_world, double scale, double logit) {
  PairEdge e;
  e.reference = reference;
  const Rigid3 rel = target_cam_from_world * reference_cam_from_world.Inverse();
  e.target_from_reference = Rigid3(rel.rotation(), scale * rel.translation());
  e.rotation_logit = e.translation_logit = logit;
  return e;
}

}  // namespace rrr
