// data_loaders/readers/mapfree: reader for Map-free Relocalization (nianticlabs/map-free-reloc),
// registry name "mapfree".
//
// Layout under the root (the official release, as read by lib/datasets/mapfree.py):
//   <train|val|test>/<sNNNNN>/seq0/frame_NNNNN.jpg, seq1/frame_NNNNN.jpg
//   <split>/<sNNNNN>/poses.txt        "seqK/frame_NNNNN.jpg qw qx qy qz tx ty tz", w2c (X_c = R X_w + t)
//   <split>/<sNNNNN>/intrinsics.txt   "seqK/frame_NNNNN.jpg fx fy cx cy W H"
// Lines containing '#' are comments (as in the official loader). One sequence per
// "<sNNNNN>/seqK"; frames are that folder's images that have a pose line, in name order.
//
// Conversions: quaternion wxyz + t is a w2c -> WorldFromCamFromExtrinsic. No ground-truth depth:
// the release has only monocular estimates (frame_NNNNN.<estimator>.png), which are not read;
// frames carry images, poses and intrinsics (CUT3R's COLMAP-MVS depth for MapFree is not released
// in a documented layout). Metric (the official poses are in metres); static.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterMapFree(DatasetRegistry& registry);

}  // namespace rrr
