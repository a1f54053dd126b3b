// rrr/export/track_fusion: 3D points with tracks from per-frame depth maps and poses, so that a
// COLMAP model of a reconstruction can be bundle-adjusted.
//
// A feed-forward reconstruction has no feature matches; what ties the frames together is their
// geometry. Frames are added in order. Each track is a 3D point (the mean of its observations'
// unprojections); a track seen in one of the last `window` frames is projected into the new frame
// and continued there when the pixel it lands on (rounded) has a confident depth within
// `depth_tolerance` (relative) of the point's depth: an occluder or a disagreeing depth map ends
// it. At most one observation per stride x stride cell of a frame; cells no track reached seed new
// tracks at their centre pixel. At the end, an observation whose pixel lies more than
// `max_reprojection_error` pixels from the projection of its track's final point is dropped, and
// tracks shorter than `min_track_length` go; of more than `max_points`, the longest are kept.
// Memory: the tracks that can still be continued, plus those long enough to be kept.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"
#include "rrr/io/colmap_model.h"

namespace rrr {

struct TrackFusionOptions {
  int stride = 4;                       // one observation per stride x stride pixels of a frame
  int window = 8;                       // a track can be continued up to this many frames after it was last seen
  double depth_tolerance = 0.02;        // |frame depth - point depth| / point depth to continue a track
  double confidence_quantile = 0.5;     // per frame, pixels below this confidence quantile are not used
  double max_reprojection_error = 2.0;  // pixels; farther observations are dropped at the end
  int min_track_length = 3;             // observations a kept point needs
  int64_t max_points = 300000;          // point budget (the longest tracks are kept)
  void Visit(OptionVisitor& v);
  // InputError naming the field, as `prefix` + name (the section's place in an options tree).
  void Check(const std::string& prefix = "") const;
};

// One frame: z-depth and confidence (height, width) row-major, colour RGB (or nullptr: grey).
struct TrackFusionFrame {
  Rigid3 world_from_cam;
  PinholeIntrinsics intrinsics;  // rrr's convention: pixel (u, v) is the point (u, v)
  int width = 0, height = 0;
  const float* depth = nullptr;
  const float* confidence = nullptr;
  const uint8_t* rgb = nullptr;
};

struct TrackFusionSummary {
  int64_t frames = 0, points = 0, observations = 0;
  double mean_track_length = 0.0, mean_reprojection_error = 0.0;  // pixels
  int64_t dropped_short = 0, dropped_budget = 0, dropped_observations = 0;
};

class TrackFusion {
 public:
  explicit TrackFusion(const TrackFusionOptions& options);
  ~TrackFusion();
  TrackFusion(const TrackFusion&) = delete;
  TrackFusion& operator=(const TrackFusion&) = delete;

  void AddFrame(const TrackFusionFrame& frame);

  // The COLMAP model of the frames added so far: image k (id k + 1) named `names[k]` with camera
  // k + 1 (PINHOLE, COLMAP's pixel-centre convention: cx + 0.5, cy + 0.5, keypoints at u + 0.5),
  // cam_from_world poses, the kept points with their tracks and mean reprojection errors.
  ColmapModel Finish(const std::vector<std::string>& names, TrackFusionSummary* summary = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rrr
