#include "rrr/stream/outlier_gate.h"

namespace rrr {

GateVerdict OutlierGate::Evaluate(double frame_score) {
  GateVerdict v;
  if (!options_.enabled) return v;
  if (!calibrated()) {
    v.calibrating = true;
    calibration_sum_ += frame_score;
    ++calibrated_count_;
    return v;
  }
  v.threshold = options_.threshold_ratio * baseline();
  if (frame_score < v.threshold) {
    v.rejected = true;
    ++consecutive_rejections_;
    if (consecutive_rejections_ >= options_.max_consecutive_rejections) {
      v.loss_of_track = true;
      consecutive_rejections_ = 0;
    }
  } else {
    consecutive_rejections_ = 0;
  }
  return v;
}

}  // namespace rrr
