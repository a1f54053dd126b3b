// eval/benchmark_reconstruct: reconstruct a benchmark's sequences with a checkpoint (see the header).
#include "eval/benchmark_reconstruct.h"

#include <functional>
#include <memory>

#include <nlohmann/json.hpp>

#include "eval/benchmark_common.h"
#include "eval/sequence_frame_source.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
#include "rrr/stream/outlier_gate.h"
#include "rrr/reconstruct/reconstruct_run.h"
#include "rrr/reconstruct/run_stats.h"

namespace rrr {

std::string BenchmarkStreamPreset(const std::string& benchmark) {
  for (const char* single_pass :
       {"dl3dv_pose", "scannet_pose_long", "tum_dynamics_pose_long", "sevenscenes_pointmap_long"}) {
    if (benchmark == single_pass) return "paper-single-pass";
  }
  return "paper";
}

ReconstructRunOptions ResolveBenchmarkReconstruction(const BenchmarkReconstructOptions& options,
                                                     const std::string& input, const std::string& out_dir) {
  ReconstructRunOptions run;
  run.input = input;
  run.out_dir = out_dir;
  run.checkpoint = options.checkpoint;
  run.model_config = options.model_config;
  run.mode = options.mode;
  run.preset = options.preset.empty() ? BenchmarkStreamPreset(options.benchmark) : options.preset;
  ResolveReconstructOptions(run, options.overrides);
  return run;
}

namespace {

// One run into `out_dir` with per-run stats, written to eval_run.json.
SequenceReconstruction RunOne(const std::string& name, const std::string& input_name, const std::string& dataset,
                              const BenchmarkReconstructOptions& options, const std::string& out_dir,
                              const std::function<std::unique_ptr<FrameSource>(const FrameSourceOptions&)>& open) {
  const ReconstructRunOptions run = ResolveBenchmarkReconstruction(options, input_name, out_dir);
  CreateDirectories(run.out_dir);
  RRR_LOG(kInfo) << "reconstructing " << name << " into " << run.out_dir;
  const bool reset = ResetPeakResidentBytes();
  const ReconstructRunReport report = RunReconstruction(run, open(run.input_options));
  SequenceReconstruction r;
  r.name = name;
  r.out_dir = run.out_dir;
  r.frames = report.frames;
  r.written = report.written;
  r.rejected = report.rejected;
  r.seconds = report.seconds;
  r.load_seconds = report.load_seconds;
  const double run_seconds = report.seconds - report.load_seconds;
  r.frames_per_second = run_seconds > 0 ? static_cast<double>(report.frames) / run_seconds : 0.0;
  r.peak_resident_mb = static_cast<double>(PeakResidentBytes()) / (1024.0 * 1024.0);
  r.peak_reset = reset;
  nlohmann::json j;
  j["sequence"] = name;
  j["dataset"] = dataset;
  j["checkpoint"] = options.checkpoint;
  j["model_config"] = options.model_config;
  j["mode"] = ReconstructionModeName(options.mode);
  j["preset"] = run.preset;
  j["overrides"] = options.overrides;
  j["device"] = report.device;
  j["frames"] = r.frames;
  j["written"] = r.written;
  j["rejected"] = r.rejected;
  j["seconds"] = r.seconds;
  j["load_seconds"] = r.load_seconds;
  j["frames_per_second"] = r.frames_per_second;
  j["peak_resident_mb"] = r.peak_resident_mb;
  j["peak_reset"] = r.peak_reset;
  WriteFileAtomic(run.out_dir + "/eval_run.json", j.dump(2) + "\n");
  return r;
}

}  // namespace

std::vector<SequenceReconstruction> ReconstructBenchmarkSequences(const std::string& dataset, const std::string& root,
                                                                  const std::vector<std::string>& params,
                                                                  const std::vector<std::string>& sequences,
                                                                  const BenchmarkReconstructOptions& options,
                                                                  const std::string& predictions_dir,
                                                                  const BenchmarkFrameSelection& select) {
  const DatasetPtr data = OpenBenchmarkDataset(dataset, root, params, sequences);
  std::vector<SequenceReconstruction> runs;
  for (const std::string& name : data->ListSequences()) {
    const SequencePtr seq = select ? select(data->OpenSequence(name)) : data->OpenSequence(name);
    if (seq->empty()) throw InputError(root, name, "sequence has no frames in the benchmark's subset", "frames");
    const std::string input = dataset + ":" + root + "/" + name;
    runs.push_back(RunOne(name, input, dataset, options, predictions_dir + "/" + name,
                          [&](const FrameSourceOptions& o) { return OpenSequenceFrameSource(seq, o, input); }));
  }
  if (runs.empty()) throw InputError(root, "", "no sequences", "the dataset's layout (docs/benchmarks.md)");
  return runs;
}

std::vector<SequenceReconstruction> ReconstructRobustnessStreams(const std::vector<PlannedStream>& streams,
                                                                 int clean_prefix,
                                                                 const BenchmarkReconstructOptions& options,
                                                                 const std::string& predictions_dir) {
  const GateOptions gate = ResolveBenchmarkReconstruction(options, "robustness streams", predictions_dir).stream.gate;
  if (options.mode == ReconstructionMode::kStream && gate.enabled && clean_prefix < GateCalibrationStreamFrames(gate)) {
    throw InputError("option", "calibration_prefix",
                     std::to_string(clean_prefix) +
                         " clean frames, but the outlier gate calibrates on stream frames 1.." +
                         std::to_string(gate.calibration_frames) + " (frame 0 has no reference to be scored against)",
                     "calibration_prefix >= " + std::to_string(GateCalibrationStreamFrames(gate)) +
                         " (1 + gate.calibration_frames)");
  }
  std::vector<SequenceReconstruction> runs;
  for (const PlannedStream& s : streams) {
    std::vector<std::string> files;
    for (const PlannedFrame& f : s.frames) files.push_back(f.image);
    const std::string name = s.RelativeDir();
    runs.push_back(RunOne(name, "stream " + name, "robustness", options, predictions_dir + "/" + name,
                          [&](const FrameSourceOptions& o) { return OpenImageListFrameSource(files, o, name); }));
  }
  return runs;
}

}  // namespace rrr
