// eval/benchmark_long_sequence: the long-sequence protocols of the R^3 paper (section
// "Long-Sequence Scalability", appendix "Long-Sequence Compute Cost"): camera pose on ScanNet /
// TUM-dynamics as the number of input frames grows (100, 200, ..., 1000) and dense 7-Scenes
// point maps at 200 / 500 / 1000 frames, each stream processed in one pass.
//
// No public code defines these selections (docs/eval_metrics.md); our reading, documented in
// docs/benchmarks.md: for each length N, the first N frames of every sequence at `stride`
// (default 1: consecutive frames), scored by the short benchmark's protocol (pose: Sim(3) ATE /
// RPE, 6-decimal per-sequence values, mean over sequences; point map: median shift / scale, 224
// crop, ICP, Acc / Comp / NC; no keyframe subsampling beyond `stride`). A sequence with fewer
// than N frames at that stride is left out at that length (listed under `too_short`) unless
// skip_shorter is false, when it contributes all its frames.
//
// Layout: predictions of length N live in <predictions>/n<N>/<sequence>/ (one run per length:
// a full-context run, or a stream whose end-of-run refinement sees only N frames, differs from
// a prefix of a longer run); results of length N go to <out>/n<N>/ exactly as the short
// benchmark writes them, and <out>/results.{json,md} hold one row per length.
#pragma once

#include <string>
#include <vector>

#include "eval/benchmark_common.h"
#include "eval/benchmark_pointmap.h"
#include "eval/benchmark_pose.h"
#include "rrr/core/options.h"

namespace rrr {

struct LongSequenceSelection {
  std::vector<int> lengths;  // frames per stream, e.g. 100, 200, ..., 1000
  int64_t stride = 1;        // take every stride-th frame from the start
  bool skip_shorter = true;  // leave out sequences with fewer than N frames at a length N

  void Visit(OptionVisitor& v);
  void Check() const;
};

// A pose benchmark swept over lengths: the short benchmark's options (their dataset_params minus
// first / stride / max_frames, which the selection sets) plus the selection.
struct LongPoseBenchmarkOptions {
  PoseBenchmarkOptions pose;
  LongSequenceSelection selection;
  void Visit(OptionVisitor& v);  // the pose fields at the top level, then lengths / stride / skip_shorter
  void Check() const;
};

struct LongPointmapBenchmarkOptions {
  PointmapBenchmarkOptions pointmap;
  LongSequenceSelection selection;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// "scannet_pose_long", "tum_dynamics_pose_long" (lengths 100 ... 1000) and
// "sevenscenes_pointmap_long" (200, 500, 1000); = configs/eval/<name>.yaml.
std::vector<std::string> LongPoseBenchmarkNames();
std::vector<std::string> LongPointmapBenchmarkNames();
LongPoseBenchmarkOptions LongPoseBenchmarkPreset(const std::string& benchmark);
LongPointmapBenchmarkOptions LongPointmapBenchmarkPreset(const std::string& benchmark);

// The short benchmark's options at length N, restricted to the sequences long enough for it
// (`too_short` receives the others; empty options.sequences means none is long enough).
PoseBenchmarkOptions PoseOptionsAtLength(const LongPoseBenchmarkOptions& options, const std::string& root,
                                         int64_t length, std::vector<std::string>* too_short);
PointmapBenchmarkOptions PointmapOptionsAtLength(const LongPointmapBenchmarkOptions& options, const std::string& root,
                                                 int64_t length, std::vector<std::string>* too_short);

// One row of the sweep.
struct LongSequenceRow {
  int64_t length = 0;
  std::vector<std::string> too_short;
  std::size_t num_sequences = 0;  // evaluated (pose) / scored (point map)
  bool evaluated = false;         // false when no sequence is long enough
  // pose
  double ate = 0, rpe_trans = 0, rpe_rot_deg = 0;
  // point map
  PointmapMetrics pointmap;
  double mean_fps = 0, peak_memory_mb = 0;
  bool has_stats = false;
};

struct LongSequenceResult {
  enum class Kind { kPose, kPointmap };  // which benchmark family's sweep (JSON "kind": pose, pointmap)
  std::string benchmark;
  Kind kind = Kind::kPose;
  std::vector<LongSequenceRow> rows;
};

LongSequenceRow LongRowFromPose(int64_t length, const PoseBenchmarkResult& r, std::vector<std::string> too_short);
LongSequenceRow LongRowFromPointmap(int64_t length, const PointmapBenchmarkResult& r,
                                    std::vector<std::string> too_short);

// One length's selection, handed to the sweep's hook before it is scored.
struct LongSequenceStage {
  int length = 0;
  std::string tag;                     // "n<N>": the sub-folder of predictions and results
  std::string dataset;                 // reader registry name
  std::vector<std::string> params;     // reader params at this length
  std::vector<std::string> sequences;  // the sequences long enough (never empty here)
  BenchmarkFrameSelection select;      // point maps: the frames of each sequence
  std::vector<std::string> too_short;  // left out at this length
};
// Returns false to stop before scoring (--plan-only writes the plan); --checkpoint reconstructs
// the stage into <predictions>/<tag> and returns true.
using LongSequenceHook = std::function<bool(const LongSequenceStage&)>;

// The sweeps: per length, the short benchmark's options at that length (lengths with no
// sequence long enough give an unevaluated row without calling the hook), `hook`, the short
// runner over <predictions_dir>/n<N> with its results written to <out_dir>/n<N>/. Rows of
// stopped lengths are not evaluated.
LongSequenceResult RunLongPoseSweep(const std::string& benchmark, const LongPoseBenchmarkOptions& options,
                                    const std::string& root, const std::string& predictions_dir,
                                    const std::string& out_dir, const LongSequenceHook& hook);
LongSequenceResult RunLongPointmapSweep(const std::string& benchmark, const LongPointmapBenchmarkOptions& options,
                                        const std::string& root, const std::string& predictions_dir,
                                        const std::string& out_dir, const LongSequenceHook& hook);

// <out>/results.json and <out>/results.md (one row per length: frames, sequences, the metric
// means, FPS, peak memory), compute_cost.csv and compute_cost.svg (below), atomically.
void WriteLongSequenceResult(const LongSequenceResult& result, const std::string& out_dir);
// The paper's compute-cost figure under the long-sequence protocol: one row per length (mean frames
// per second over the sequences, peak resident memory) as compute_cost.csv
// ("length,num_sequences,mean_frames_per_second,peak_resident_mb", empty cells without run stats)
// and compute_cost.svg (both against the length); WriteLongSequenceResult writes both to OUT.
std::string ComputeCostCsv(const LongSequenceResult& result);
std::string ComputeCostSvg(const LongSequenceResult& result);
std::string LongSequenceMarkdown(const LongSequenceResult& result);

}  // namespace rrr
