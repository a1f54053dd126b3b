#include "rrr/stream/segment_manager.h"

#include <algorithm>
#include <numeric>

namespace rrr {

const char* ResetReasonName(ResetReason reason) {
  switch (reason) {
    case ResetReason::kNone: return "none";
    case ResetReason::kLossOfTrack: return "loss_of_track";
    case ResetReason::kLengthCap: return "length_cap";
    case ResetReason::kDrought: return "drought";
  }
  return "none";
}

ResetReason SegmentManager::AfterFrame(bool accepted, bool scored, double frame_score, bool loss_of_track) {
  ++frames_in_segment_;
  if (loss_of_track && options_.reset_on_loss_of_track) return ResetReason::kLossOfTrack;
  if (options_.drought_enabled && scored) {
    if (static_cast<int>(warmup_scores_.size()) < options_.drought_warmup_frames) {
      warmup_scores_.push_back(frame_score);
    }
    recent_scores_.push_back(frame_score);
    while (static_cast<int>(recent_scores_.size()) > options_.drought_length) recent_scores_.pop_front();
    if (cooldown_ > 0) --cooldown_;
    const double warmup = warmup_scores_.empty() ? 0.0
                                                 : std::accumulate(warmup_scores_.begin(), warmup_scores_.end(), 0.0) /
                                                       warmup_scores_.size();
    const double threshold = std::max(options_.drought_threshold, options_.drought_threshold_pct / 100.0 * warmup);
    const bool window_full = static_cast<int>(recent_scores_.size()) == options_.drought_length;
    const bool all_low = window_full && std::all_of(recent_scores_.begin(), recent_scores_.end(),
                                                    [&](double s) { return s < threshold; });
    if (all_low && frames_in_segment_ >= options_.min_segment_frames && cooldown_ == 0) {
      cooldown_ = options_.num_bridge_frames + options_.drought_length;
      return ResetReason::kDrought;
    }
  }
  if (options_.max_segment_frames > 0 && frames_in_segment_ >= options_.max_segment_frames) {
    return ResetReason::kLengthCap;
  }
  return ResetReason::kNone;
}

void SegmentManager::BeginSegment() {
  ++segment_;
  RestartCount();
}

void SegmentManager::RestartCount() {
  frames_in_segment_ = 0;
  warmup_scores_.clear();
  recent_scores_.clear();
}

std::vector<int64_t> SegmentManager::SelectBridge(const std::vector<int64_t>& recent_accepted,
                                                  const std::vector<int64_t>& cache_order) const {
  const std::vector<int64_t>& source = options_.bridge_source == BridgeSource::kCache ? cache_order : recent_accepted;
  const std::size_t n = std::min<std::size_t>(source.size(), options_.num_bridge_frames);
  return std::vector<int64_t>(source.end() - n, source.end());
}

}  // namespace rrr
