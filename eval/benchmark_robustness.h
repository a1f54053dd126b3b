// eval/benchmark_robustness: the distractor-robustness benchmarks (ETH3D, RobustNeRF) of the R^3
// paper's appendix "Robustness Details" (docs/eval_metrics.md section 4), over a method's
// per-frame accept / reject decisions.
//
// Streams: for each scene, the clean pool is that scene's frames not flagged as distractors and
// the distractor pool is the clean frames of every other scene of the dataset (scene order of
// the reader, frames in order); each trial t of a setting N_n is SampleDistractorStream(N_c, N_n,
// prefix 4, seed base_seed + t). PlanRobustnessStreams lists them; WriteRobustnessStreams writes
// <out>/streams/<scene>/n<N_n>/trial_<t>.txt ("clean|distractor <TAB> image path" per line, in
// stream order) so that any method can be run on exactly these streams.
// Decisions: <predictions>/<scene>/n<N_n>/trial_<t>/decisions.txt, one line per stream frame,
// "1" / "accept" or "0" / "reject" ('#' comments); where that file is absent, the
// keyframes.json that `rrr reconstruct` wrote into that folder (docs/outputs.md) for a run on the
// stream's images in stream order: a "frame" event accepts the frame, a "rejection" event rejects
// it, a source frame listed as "skipped" (unreadable) counts as not accepted. Scores: ScoreFiltering per trial (SR,
// clean accept, BFS), averaged over trials, then the mean over scenes per setting. Pose accuracy (the paper's table has
// an ATE column): where a trial folder holds camera poses (ReadTrialPoses), the Sim(3)-aligned ATE over its accepted
// clean frames (EvaluateTrialPoses), averaged the same way.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "eval/robustness_metrics.h"
#include "rrr/core/options.h"
#include "rrr/geometry/rigid3.h"

namespace rrr {

struct RobustnessBenchmarkOptions {
  std::string dataset;  // eth3d | robustnerf
  std::vector<std::string> dataset_params;
  std::vector<std::string> sequences;              // scenes (empty = all)
  int num_clean = 14;                              // N_c
  std::vector<int> num_distractors = {5, 14, 30};  // settings Small / Medium / Large
  // Clean stream frames before the first possible distractor: frame 0 and the outlier gate's N_cal = 3
  // calibration frames (GateCalibrationStreamFrames), so no distractor enters the baseline. The paper
  // keeps "the first three frames clean as a calibration prefix", counting the frames the gate scores.
  int calibration_prefix = 4;
  int trials = 10;
  int64_t base_seed = 0;

  void Visit(OptionVisitor& v);
  void Check() const;
};

// "eth3d_robustness" (N_c 14, N_n 5/14/30), "robustnerf_robustness" (N_c 30, N_n 10/30/50).
RobustnessBenchmarkOptions RobustnessBenchmarkPreset(const std::string& benchmark);
std::vector<std::string> RobustnessBenchmarkNames();

struct PlannedFrame {
  bool is_distractor = false;
  std::string scene, name, image;  // source scene, frame name, image file
  bool has_pose = false;           // the reader's ground-truth pose (clean frames: the scored scene's)
  Rigid3 world_from_cam;
};
struct PlannedStream {
  std::string scene;
  int num_distractors = 0, trial = 0;
  uint64_t seed = 0;
  std::vector<PlannedFrame> frames;
  std::string RelativeDir() const;  // "<scene>/n<N>/trial_<t>"
};

std::vector<PlannedStream> PlanRobustnessStreams(const RobustnessBenchmarkOptions& options, const std::string& root);
void WriteRobustnessStreams(const std::vector<PlannedStream>& streams, const std::string& out_dir);

// Reads decisions.txt (accepted per line); InputError naming the file and line.
std::vector<bool> ReadDecisions(const std::string& path);

// The accept decisions of a reconstruct run on a stream of `num_frames` source frames, from its
// keyframes.json. Stream frame ids number the readable source frames in order (skipped ones take
// no id); each of them must have exactly one "frame" or "rejection" event. InputError naming the
// file otherwise (a run on another stream, a truncated file).
std::vector<bool> ReadKeyframesDecisions(const std::string& path, std::size_t num_frames);

// The decisions of one trial folder: decisions.txt, else keyframes.json (InputError naming both
// when neither exists).
std::vector<bool> ReadTrialDecisions(const std::string& trial_dir, std::size_t num_frames);

// The pose accuracy of one trial: Sim(3)-aligned ATE (RMSE, ground-truth units) over the clean
// frames the method accepted and gave a pose, against the reader's ground truth. `evaluated` is
// false, with the reason, when the trial folder has no poses or fewer than 3 such frames.
struct TrialPoseError {
  bool evaluated = false;
  std::string reason;
  std::size_t num_poses = 0;
  double ate = 0.0;
};

// The poses of a trial folder, by stream position (`num_frames` source frames): with keyframes.json
// (a `rrr reconstruct` run), camera/NNNNNN.npz of each output, placed by its frame event's
// source_index; with decisions.txt, camera/NNNNNN.npz named by the stream position, for the
// accepted frames that have one. Empty when the folder has no camera/ poses. InputError naming the
// file for an output without a source index or a position outside the stream.
std::vector<std::pair<std::size_t, Rigid3>> ReadTrialPoses(const std::string& trial_dir, std::size_t num_frames);

TrialPoseError EvaluateTrialPoses(const std::vector<PlannedFrame>& frames, const std::vector<bool>& accepted,
                                  const std::vector<std::pair<std::size_t, Rigid3>>& poses);

struct RobustnessSetting {
  int num_distractors = 0;
  std::vector<std::string> scenes;
  std::vector<FilteringScore> per_scene;  // averaged over trials
  FilteringScore mean;                    // over scenes (success_rate, clean_accept, bfs)
  // ATE on the accepted clean frames: per scene the mean over its evaluated trials, and the mean over
  // the scenes that have one; NaN where no trial was evaluated.
  std::vector<double> per_scene_ate;
  std::vector<int> per_scene_ate_trials;  // trials evaluated
  double mean_ate = 0.0;
};
struct RobustnessBenchmarkResult {
  std::string benchmark;
  RobustnessBenchmarkOptions options;
  std::vector<RobustnessSetting> settings;
};

RobustnessBenchmarkResult RunRobustnessBenchmark(const std::string& benchmark,
                                                 const RobustnessBenchmarkOptions& options, const std::string& root,
                                                 const std::string& predictions_dir);
// <out>/results.json and results.md (SR and BFS per scene and setting), atomically.
void WriteRobustnessBenchmarkResult(const RobustnessBenchmarkResult& result, const std::string& out_dir);
std::string RobustnessBenchmarkMarkdown(const RobustnessBenchmarkResult& result);

}  // namespace rrr
