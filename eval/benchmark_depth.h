// eval/benchmark_depth: the video-depth benchmarks (Sintel, Bonn, KITTI) of CUT3R's
// eval/video_depth run over a method's outputs in the per-frame layout (docs/outputs.md).
//
// Per sequence (docs/eval_metrics.md section 3): ground-truth depth from the dataset reader with
// its evaluation subset (Sintel all frames of the 14 sequences, Bonn [30:140], KITTI the first
// 110 gathered frames), predictions <predictions>/<sequence>/depth/NNNNNN.npy in the same order
// (one per GT frame). A prediction of another size is resized to the GT size bicubically in
// float32 (cv2.INTER_CUBIC, as CUT3R). Then EvaluateDepthSequence (one alignment per sequence,
// the dataset's cap and clip) and the valid-pixel-weighted dataset average.
#pragma once

#include <string>
#include <vector>

#include "eval/benchmark_pose.h"
#include "eval/depth_metrics.h"
#include "rrr/core/options.h"

namespace rrr {

struct DepthBenchmarkOptions {
  std::string dataset;                      // reader registry name: sintel | bonn | kitti_depth
  std::vector<std::string> dataset_params;  // reader params (the evaluation subset)
  std::vector<std::string> sequences;       // restrict to these (empty = all)
  DepthEvalOptions depth;                   // align, max_depth (valid gt < cap), clip_pred

  void Visit(OptionVisitor& v);
  void Check() const;
};

// Built-in options (= configs/eval/<name>.yaml): "sintel_depth" (cap 70, clip 70),
// "bonn_depth" (cap 70), "kitti_depth" (no cap); alignment "scale" (CUT3R run.sh).
DepthBenchmarkOptions DepthBenchmarkPreset(const std::string& benchmark);
std::vector<std::string> DepthBenchmarkNames();

struct DepthBenchmarkResult {
  std::string benchmark;
  DepthBenchmarkOptions options;
  DepthEvaluation evaluation;           // per sequence + weighted average
  std::vector<SequenceRunStats> stats;  // per sequence, same order
  double mean_fps = 0.0, peak_memory_mb = 0.0;
  std::size_t num_with_stats = 0;
};

DepthBenchmarkResult RunDepthBenchmark(const std::string& benchmark, const DepthBenchmarkOptions& options,
                                       const std::string& root, const std::string& predictions_dir);

// <out>/results.json (DepthEvaluationToJson plus run stats) and <out>/results.md (Abs Rel,
// delta < 1.25, FPS, peak memory per sequence and the weighted average), atomically.
void WriteDepthBenchmarkResult(const DepthBenchmarkResult& result, const std::string& out_dir);
std::string DepthBenchmarkMarkdown(const DepthBenchmarkResult& result);

}  // namespace rrr
