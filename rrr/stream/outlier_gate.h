// rrr/stream/outlier_gate: post-hoc rejection of frames whose pair confidence collapses.
//
// The baseline is the mean frame score of the first N_cal scored frames of the stream (frames
// paired with at least one reference); a later frame scoring below tau_out * baseline is rejected
// (no pose, no bank entry, its KV entries evicted), and N_rej rejections in a row are a loss of
// track. The baseline is kept across segment resets, so a burst of off-scene frames cannot
// recalibrate the gate to itself.
#pragma once

#include "rrr/stream/stream_options.h"

namespace rrr {

struct GateVerdict {
  bool calibrating = false;  // the frame is part of the baseline (always accepted)
  bool rejected = false;
  bool loss_of_track = false;  // this rejection is the N_rej-th in a row
  double threshold = 0.0;      // tau_out * baseline (0 while calibrating or disabled)
};

// The stream frames the gate's baseline comes from, counted from the stream's first frame: frame 0
// (no reference, so no score) and the N_cal scored frames after it. A benchmark that keeps a clean
// prefix must keep this many frames clean for the baseline to be clean (eval/benchmark_robustness).
inline int GateCalibrationStreamFrames(const GateOptions& options) { return 1 + options.calibration_frames; }

class OutlierGate {
 public:
  explicit OutlierGate(const GateOptions& options) : options_(options) {}
  GateVerdict Evaluate(double frame_score);
  void ClearRejections() { consecutive_rejections_ = 0; }
  bool calibrated() const { return calibrated_count_ >= options_.calibration_frames; }
  double baseline() const { return calibrated_count_ > 0 ? calibration_sum_ / calibrated_count_ : 0.0; }
  int consecutive_rejections() const { return consecutive_rejections_; }

 private:
  GateOptions options_;
  int calibrated_count_ = 0;
  double calibration_sum_ = 0.0;
  int consecutive_rejections_ = 0;
};

}  // namespace rrr
