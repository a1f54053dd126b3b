// eval/benchmark_pose: the camera-pose benchmarks (Sintel, TUM-dynamics, ScanNet) of CUT3R /
// MonST3R run over a method's outputs in the per-frame layout (docs/outputs.md).
//
// Per sequence (docs/eval_metrics.md section 1): the ground truth comes from the dataset reader
// with its evaluation subset (data_loaders/eval_readers), the prediction from
// <predictions>/<sequence>/camera/NNNNNN.npz (`pose` = world_from_cam) or trajectory.tum. When
// both have the same length the prediction takes the ground-truth timestamps (as CUT3R's
// launch.py does); with fewer outputs than GT frames (frames the run rejected) and a
// keyframes.json in the folder, output i takes the GT timestamp of the stream frame keyframes.json
// gives it (reconstruct's runs on the subset: stream frame = GT frame); then EvaluateTrajectory
// (evo-exact ATE / RPE, Sim(3), association within 0.01 s). Per-sequence values are rounded to 6 decimals (evo's result
// files) before the dataset mean over sequences. Sequences whose alignment is degenerate are skipped, as CUT3R does.
#pragma once

#include <string>
#include <vector>

#include "eval/trajectory_metrics.h"
#include "rrr/core/options.h"
#include "rrr/geometry/trajectory.h"

namespace rrr {

// Which file of a per-frame output folder holds the predicted poses (prediction_source).
enum class PosePredictionSource {
  kCamera,             // camera: camera/NNNNNN.npz per frame
  kTrajectory,         // trajectory: trajectory.tum
  kTrajectoryRefined,  // trajectory_refined: trajectory_refined.tum (a run with stream.refine_at_end)
};
const std::vector<std::string>& PosePredictionSourceNames();  // in enumerator order

// The markdown table's columns (table: relpose, dl3dv).
enum class PoseTableStyle {
  kRelpose,  // relpose: ATE, RPE-T, RPE-R
  kDl3dv,    // dl3dv: ATE-norm, ATE, Rot RMSE
};

struct PoseBenchmarkOptions {
  std::string dataset;                      // reader registry name: sintel | tum_rgbd | scannet_test
  std::vector<std::string> dataset_params;  // reader params ("stride=3", "max_frames=90", ...)
  std::vector<std::string> sequences;       // restrict to these (empty = all the reader lists)
  PosePredictionSource prediction_source = PosePredictionSource::kCamera;
  bool gt_timestamps_when_lengths_match = true;  // CUT3R: the prediction takes the GT stamps
  int sample_sequences = 0;                      // > 0: evaluate a seeded random subset of this many listed sequences
  int64_t sample_seed = 0;                       // seed of that subset (the robustness sampler's clean draw)
  PoseTableStyle table = PoseTableStyle::kRelpose;
  TrajectoryMetricsOptions metrics;

  void Visit(OptionVisitor& v);
  void Check() const;
};

// The built-in options of a pose benchmark by name (the values of configs/eval/<name>.yaml):
// "sintel_pose", "tum_dynamics_pose", "scannet_pose", "dl3dv_pose". InputError for another name.
//
// dl3dv_pose (the paper's DL3DV-Benchmark table; no public code): every frame of a seeded random
// subset of 25 of the listed scenes (sample_sequences / sample_seed: indices drawn by the first
// step of SampleDistractorStream, eval/robustness_metrics.h, and sorted; the paper's own subset is
// not published), Sim(3) ATE, ATE-norm = 100 ATE / GT path length and the RMSE of the absolute
// rotation error after alignment (docs/evaluation.md), means over scenes without rounding.
PoseBenchmarkOptions PoseBenchmarkPreset(const std::string& benchmark);
std::vector<std::string> PoseBenchmarkNames();

// The sequences the benchmark evaluates: the reader's list (restricted to options.sequences),
// then the seeded subset when sample_sequences > 0 (InputError when fewer are listed).
std::vector<std::string> PoseBenchmarkSequenceList(const PoseBenchmarkOptions& options, const std::string& root);

// Throughput of a run, from the last line of its run_stats.jsonl (docs/outputs.md).
struct SequenceRunStats {
  bool present = false;
  double frames_per_second = 0.0;
  double peak_resident_mb = 0.0;
};
// Absent file -> present = false; a malformed line is an InputError naming the file and line.
SequenceRunStats ReadRunStats(const std::string& path);
// The run stats of one per-frame output folder: <dir>/eval_run.json when present (written by a
// `rrr eval --checkpoint` run: per-run frames / s and peak memory, eval/benchmark_reconstruct.h),
// else the last line of <dir>/run_stats.jsonl, else present = false.
SequenceRunStats ReadSequenceRunStats(const std::string& dir);

// The world_from_cam pose of one camera/NNNNNN.npz ('pose', (4, 4) or (3, 4), any float dtype),
// as a TUM pose (normalised quaternion); InputError naming the file for a missing or bad array.
Rigid3 ReadPredictedCameraPose(const std::string& npz_path);

// The predicted trajectory of one per-frame output folder. kCamera: every camera/NNNNNN.npz in
// index order (indices must be 0..N-1 without gaps), timestamps = indices; the trajectories: the
// TUM file as written.
Trajectory ReadPredictedTrajectory(const std::string& dir, PosePredictionSource source);

// Rounds like Python's "{:.6f}" and float() back (evo's result files).
double RoundTo6Decimals(double value);

struct PoseSequenceResult {
  std::string name;
  std::size_t gt_frames = 0, predicted_frames = 0;
  bool outputs_mapped_by_keyframes = false;  // fewer outputs than GT frames, matched via keyframes.json
  bool evaluated = false;
  std::string skip_reason;                               // when !evaluated
  double ate = 0.0, rpe_trans = 0.0, rpe_rot_deg = 0.0;  // rounded to 6 decimals
  TrajectoryMetrics metrics;                             // unrounded
  SequenceRunStats stats;
  Trajectory ground_truth, estimate;  // the inputs handed to EvaluateTrajectory
};

struct PoseBenchmarkResult {
  std::string benchmark;
  PoseBenchmarkOptions options;
  std::vector<PoseSequenceResult> sequences;
  std::size_t num_evaluated = 0;
  double ate = 0.0, rpe_trans = 0.0, rpe_rot_deg = 0.0;  // means over evaluated sequences
  double ate_norm_pct = 0.0, rot_rmse_deg = 0.0;         // unrounded means (the DL3DV table)
  double mean_fps = 0.0, peak_memory_mb = 0.0;           // over sequences with run stats
  std::size_t num_with_stats = 0;
};

// Runs the benchmark over `root` (the dataset in its native layout) and `predictions_dir`
// (one per-frame output folder per sequence, named like the reader's sequence). A missing or
// malformed prediction is an InputError naming the file.
PoseBenchmarkResult RunPoseBenchmark(const std::string& benchmark, const PoseBenchmarkOptions& options,
                                     const std::string& root, const std::string& predictions_dir);

// Writes (atomically) <out>/results.json, <out>/results.md (the paper's layout: ATE, RPE trans,
// RPE rot, FPS, peak memory; one row per sequence and the mean), and per evaluated sequence
// <out>/<seq>/metrics.json plus gt.tum / est.tum, the exact inputs of the metric, so that
// `rrr eval-traj --gt <out>/<seq>/gt.tum --est <out>/<seq>/est.tum` reproduces its numbers.
void WritePoseBenchmarkResult(const PoseBenchmarkResult& result, const std::string& out_dir);
std::string PoseBenchmarkMarkdown(const PoseBenchmarkResult& result);

}  // namespace rrr
