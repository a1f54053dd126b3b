// rrr/stream/segment_manager: when a segment ends and which frames bridge it to the next.
//
// A segment ends on loss of track (the gate), at the length cap L_max (frames pushed in the
// segment, bridge frames not counted), or -- official modes long / strided -- on a drought:
// drought_length consecutive frame scores below max(drought_threshold, pct% of the mean score of
// the segment's first warmup frames, anchor skipped), once the segment has min_segment_frames and
// outside the cooldown (bridge + drought_length frames) after the last attempt.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "rrr/stream/stream_options.h"

namespace rrr {

enum class ResetReason { kNone, kLossOfTrack, kLengthCap, kDrought };
const char* ResetReasonName(ResetReason reason);

class SegmentManager {
 public:
  explicit SegmentManager(const SegmentOptions& options) : options_(options) {}

  // Called once per pushed frame after the gate; returns why the segment must end now (or kNone).
  ResetReason AfterFrame(bool accepted, bool scored, double frame_score, bool loss_of_track);
  // Starts the next segment.
  void BeginSegment();
  // A rejected replay: the segment goes on, but its length, warmup and drought window restart
  // (the official last_fallback_frame_id moves to the attempt); the cooldown stays.
  void RestartCount();

  // The bridge: the last num_bridge_frames of `recent_accepted` (bridge_source recent) or of
  // `cache_order` (bridge_source cache), oldest first.
  std::vector<int64_t> SelectBridge(const std::vector<int64_t>& recent_accepted,
                                    const std::vector<int64_t>& cache_order) const;

  int segment() const { return segment_; }
  int frames_in_segment() const { return frames_in_segment_; }

 private:
  SegmentOptions options_;
  int segment_ = 0;
  int frames_in_segment_ = 0;
  std::vector<double> warmup_scores_;
  std::deque<double> recent_scores_;
  int cooldown_ = 0;
};

}  // namespace rrr
