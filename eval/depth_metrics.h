// eval/depth_metrics: video-depth metrics as CUT3R's eval/video_depth computes them.
//
// Pipeline per sequence (docs/eval_metrics.md section 3; CUT3R tools.py::depth_evaluation):
//  1. The prediction of each frame is resized to the GT size with bicubic interpolation
//     (cv2.INTER_CUBIC) when the sizes differ.
//  2. Valid pixels: gt > 0, and gt < max_depth when a cap is set, over all frames jointly.
//  3. One alignment per sequence, fitted on the valid pixels:
//       none        s = 1, t = 0 (metric depth);
//       median      s = median(gt) / median(pred), both the lower middle value (torch.median);
//       scale       IRLS for the L1 fit: s0 = mean(gt) / mean(pred), 10 times
//                   w = 1 / (|s p - g| + 1e-8), s = sum(w p g) / sum(w p^2); then s = max(s, 1e-3);
//       scale-shift Adam (lr 1e-4, betas 0.9 / 0.999, eps 1e-8) on sum |s p + t - g| from
//                   s = median ratio, t = 0, up to 1000 steps, stopping after the step whose
//                   loss differs from the previous step's loss by less than 1e-6.
//  4. The aligned prediction is clamped to at most clip_pred when set.
//  5. Abs Rel = mean |p - g| / g, Sq Rel = mean (p - g)^2 / g, RMSE, log RMSE (p clamped to at
//     least 1e-5 first, also for the deltas), delta_k = fraction with max(p/g, g/p) < 1.25^k.
// Dataset value = the average of the per-sequence metrics weighted by valid-pixel count.
// Everything is computed in double precision.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rrr/core/options.h"

namespace rrr {

// How a sequence's prediction is aligned to the ground truth (align: none, median, scale, scale-shift).
enum class DepthAlignment { kNone, kMedian, kScale, kScaleShift };
const std::vector<std::string>& DepthAlignmentNames();  // in enumerator order

struct DepthEvalOptions {
  DepthAlignment align = DepthAlignment::kMedian;
  double max_depth = 0.0;          // valid = 0 < gt < max_depth; 0 = no cap (valid = gt > 0)
  double clip_pred = 0.0;          // clamp the aligned prediction to at most this; 0 = off
  double adam_lr = 1e-4;           // scale-shift: Adam learning rate (CUT3R's default)
  int adam_max_iterations = 1000;  // scale-shift: step limit
  double adam_tolerance = 1e-6;    // scale-shift: stop when |loss change| < this

  void Visit(OptionVisitor& v);
  void Check() const;
};

// One depth map, row-major, height x width.
struct DepthMap {
  int height = 0;
  int width = 0;
  std::vector<double> values;
};

struct DepthMetrics {
  std::string name;  // sequence name ("" for a single sequence)
  double abs_rel = 0.0;
  double sq_rel = 0.0;
  double rmse = 0.0;
  double log_rmse = 0.0;
  double delta_1_25 = 0.0;    // fraction with max ratio < 1.25
  double delta_1_25_2 = 0.0;  // < 1.25^2
  double delta_1_25_3 = 0.0;  // < 1.25^3
  double scale = 1.0;         // alignment applied: p' = scale * p + shift
  double shift = 0.0;
  int adam_iterations = 0;  // scale-shift only: steps taken
  int64_t num_valid = 0;    // valid pixels over the sequence
  int num_frames = 0;
};

// Lower middle value of the sorted values (torch.median); the values are reordered.
double LowerMedian(std::vector<double>& values);

// Metrics of one sequence. pred and gt hold the same number of frames, each pair of the
// same size (resize first). Throws InputError when no pixel is valid or when a valid pixel's
// prediction is not finite; `source` names the sequence in messages.
DepthMetrics EvaluateDepthSequence(const std::vector<DepthMap>& pred, const std::vector<DepthMap>& gt,
                                   const DepthEvalOptions& options, const std::string& source = "sequence");

// Pixel-count-weighted average of per-sequence metrics (np.average with weights); the scale
// and shift of the result are those of the single sequence when there is one, else 0.
DepthMetrics AverageDepthMetrics(const std::vector<DepthMetrics>& sequences);

struct DepthEvaluation {
  DepthEvalOptions options;
  std::vector<DepthMetrics> sequences;
  DepthMetrics average;  // over sequences, weighted by num_valid
};

// Evaluates NNNNNN.npy depth maps (any numeric dtype, H x W or 1 x H x W or H x W x 1).
// Either both folders hold the .npy files of one sequence, or both hold one sub-folder per
// sequence (matched by name). Every GT frame needs a prediction of the same file name; a
// prediction of another size is resized bicubically (in float32 when it is float32, as
// OpenCV does in CUT3R) to the GT size.
DepthEvaluation EvaluateDepthFolders(const std::string& pred_dir, const std::string& gt_dir,
                                     const DepthEvalOptions& options);

// JSON: {"align", "max_depth", "clip_pred", the averaged metrics (abs_rel, sq_rel, rmse,
// log_rmse, delta_1_25, delta_1_25_2, delta_1_25_3), "scale", "shift", "num_valid",
// "sequences": [per-sequence objects]}; and a readable table.
std::string DepthEvaluationToJson(const DepthEvaluation& evaluation, int indent = -1);
std::string DepthEvaluationTable(const DepthEvaluation& evaluation);

}  // namespace rrr
