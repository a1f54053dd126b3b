// eval/benchmark_reconstruct: the `--checkpoint` half of `rrr eval --benchmark`: runs the R^3
// reconstruction (RunReconstruction, the library call behind `rrr reconstruct`) on every sequence
// of a benchmark's dataset subset and writes its per-frame outputs (docs/outputs.md) to
// <predictions>/<sequence>/, where the runners then score them exactly as a --predictions folder.
//
// Frames: the sequence as the benchmark's reader opens it (dataset_params: first / stride /
// max_frames), streamed through eval/sequence_frame_source.h, so output NNNNNN is the NNNNNN-th
// ground-truth frame. Resolution: the reconstruction's input.size (default 504, the official R^3
// long edge; CUT3R evaluates its own model at 512), changeable with reconstruct overrides.
//
// Per run it measures frames / s = frames / (run time - network load time) and the peak resident
// memory (VmHWM, reset before each run through /proc/self/clear_refs so every sequence reports its
// own peak; where the reset is refused the value is the process's peak so far and
// `peak_reset` is false), and writes them with the run's settings to <predictions>/<seq>/eval_run.json,
// which the runners prefer over run_stats.jsonl (ReadSequenceRunStats).
#pragma once

#include <string>
#include <vector>

#include "eval/benchmark_common.h"
#include "eval/benchmark_robustness.h"
#include "rrr/reconstruct/reconstruct_run.h"

namespace rrr {

struct BenchmarkReconstructOptions {
  std::string benchmark;     // whose protocol preset applies when `preset` is empty
  std::string checkpoint;    // R^3 safetensors checkpoint
  std::string model_config;  // model config (empty = R^3-Large)
  ReconstructionMode mode = ReconstructionMode::kStream;
  std::string preset;                  // stream preset name or YAML file; empty = BenchmarkStreamPreset
  std::vector<std::string> overrides;  // ReconstructRunOptions dotted overrides ("input.size=518")
};

// The stream preset of the paper's protocol for `benchmark`: "paper-single-pass" for the
// long-sequence benchmarks and dl3dv_pose (the paper runs them "in a single pass without reset"),
// "paper" for every other one (its outlier gate on, as the robustness benchmarks need).
std::string BenchmarkStreamPreset(const std::string& benchmark);

// The reconstruct options of a --checkpoint run of options.benchmark on `input` into `out_dir`: the
// preset (BenchmarkStreamPreset when empty), then the overrides, resolved and checked.
ReconstructRunOptions ResolveBenchmarkReconstruction(const BenchmarkReconstructOptions& options,
                                                     const std::string& input, const std::string& out_dir);

struct SequenceReconstruction {
  std::string name;     // sequence name (its folder under the predictions folder)
  std::string out_dir;  // <predictions>/<name>
  int64_t frames = 0;   // frames pushed
  int64_t written = 0, rejected = 0;
  double seconds = 0.0, load_seconds = 0.0;
  double frames_per_second = 0.0;
  double peak_resident_mb = 0.0;
  bool peak_reset = false;  // the peak was reset before the run (per-run peak)
};

// Reconstructs every sequence `dataset` (reader registry name) lists at `root` with `params`
// (restricted to `sequences` when not empty; frames picked by `select`) into
// <predictions_dir>/<sequence>/.
std::vector<SequenceReconstruction> ReconstructBenchmarkSequences(const std::string& dataset, const std::string& root,
                                                                  const std::vector<std::string>& params,
                                                                  const std::vector<std::string>& sequences,
                                                                  const BenchmarkReconstructOptions& options,
                                                                  const std::string& predictions_dir,
                                                                  const BenchmarkFrameSelection& select = {});

// Reconstructs every planned robustness stream (its images in stream order, through
// OpenImageListFrameSource) into <predictions_dir>/<scene>/n<N>/trial_<t>/, whose keyframes.json
// then holds the accept / reject decisions the runner scores (ReadTrialDecisions). The streams'
// clean prefix (`clean_prefix` frames) must cover every frame the outlier gate calibrates on
// (GateCalibrationStreamFrames), else a distractor could set the baseline it is judged by:
// InputError naming calibration_prefix.
std::vector<SequenceReconstruction> ReconstructRobustnessStreams(const std::vector<PlannedStream>& streams,
                                                                 int clean_prefix,
                                                                 const BenchmarkReconstructOptions& options,
                                                                 const std::string& predictions_dir);

}  // namespace rrr
