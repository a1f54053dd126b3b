// eval/benchmark_run: `rrr eval --benchmark` as a library call (see the header).
#include "eval/benchmark_run.h"

#include <algorithm>
#include <sstream>

#include "eval/benchmark_depth.h"
#include "eval/benchmark_long_sequence.h"
#include "eval/benchmark_pointmap.h"
#include "eval/benchmark_pose.h"
#include "eval/benchmark_robustness.h"
#include "rrr/core/error.h"
#include "rrr/core/options.h"

namespace rrr {

std::vector<std::string> BenchmarkNames() {
  std::vector<std::string> all;
  for (const auto& names : {PoseBenchmarkNames(), DepthBenchmarkNames(), PointmapBenchmarkNames(),
                            LongPoseBenchmarkNames(), LongPointmapBenchmarkNames(), RobustnessBenchmarkNames()}) {
    all.insert(all.end(), names.begin(), names.end());
  }
  return all;
}

std::string RunBenchmarkRequest(BenchmarkRunRequest request) {
  // reconstruct.<name>=value goes to the reconstruction, the rest to the benchmark.
  const std::string prefix = "reconstruct.";
  std::vector<std::string> benchmark_overrides;
  for (const std::string& o : request.overrides) {
    if (o.compare(0, prefix.size(), prefix) == 0) {
      request.reconstruct.overrides.push_back(o.substr(prefix.size()));
    } else {
      benchmark_overrides.push_back(o);
    }
  }
  request.overrides = benchmark_overrides;
  request.reconstruct.benchmark = request.benchmark;
  const bool from_checkpoint = !request.reconstruct.checkpoint.empty();
  if (from_checkpoint && !request.predictions.empty()) {
    throw InputError("argument", "--predictions", "given together with --checkpoint", "one of the two");
  }
  if (!from_checkpoint && !request.reconstruct.overrides.empty()) {
    throw InputError("argument", "--set " + prefix + "...", "given without --checkpoint", "--checkpoint FILE");
  }
  auto is_one_of = [](const std::string& name, const std::vector<std::string>& names) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  auto load = [&](auto& options) {
    if (!request.config.empty()) LoadOptionsFile(options, request.config);
    ApplyOverrides(VisitOf(options), request.overrides);
    options.Check();
  };
  std::ostringstream printed;
  if (is_one_of(request.benchmark, RobustnessBenchmarkNames())) {
    RobustnessBenchmarkOptions options = RobustnessBenchmarkPreset(request.benchmark);
    load(options);
    const std::vector<PlannedStream> streams = PlanRobustnessStreams(options, request.root);
    WriteRobustnessStreams(streams, request.out);
    if (request.plan_only) return printed.str();
    std::string decisions = request.predictions;
    if (from_checkpoint) {  // each stream reconstructed; its keyframes.json holds the decisions
      decisions = request.out + "/predictions";
      ReconstructRobustnessStreams(streams, options.calibration_prefix, request.reconstruct, decisions);
    }
    if (decisions.empty()) throw InputError("argument", "--predictions", "missing", "a decisions folder or --checkpoint");
    const RobustnessBenchmarkResult result = RunRobustnessBenchmark(request.benchmark, options, request.root, decisions);
    WriteRobustnessBenchmarkResult(result, request.out);
    return RobustnessBenchmarkMarkdown(result);
  }
  if (!request.plan_only && request.predictions.empty() && !from_checkpoint) {
    throw InputError("argument", "--predictions", "missing", "a predictions folder or --checkpoint");
  }
  // The frames of every sequence: --plan-only writes them to <plan_dir>; --checkpoint
  // reconstructs them into <pred_dir>. Returns false when the caller should stop (--plan-only).
  auto prepare = [&](const std::string& dataset, const std::vector<std::string>& params,
                     const std::vector<std::string>& sequences, const BenchmarkFrameSelection& select,
                     const std::string& plan_dir, const std::string& pred_dir) {
    if (request.plan_only) {
      printed << "frames of " << request.benchmark << " (lists in " << plan_dir << "):\n\n"
              << WriteFramePlan(PlanBenchmarkFrames(dataset, request.root, params, sequences, select), plan_dir)
              << "\n";
      return false;
    }
    if (from_checkpoint) {
      ReconstructBenchmarkSequences(dataset, request.root, params, sequences, request.reconstruct, pred_dir, select);
    }
    return true;
  };
  const std::string predictions = from_checkpoint ? request.out + "/predictions" : request.predictions;
  if (is_one_of(request.benchmark, LongPoseBenchmarkNames()) ||
      is_one_of(request.benchmark, LongPointmapBenchmarkNames())) {
    const bool pose = is_one_of(request.benchmark, LongPoseBenchmarkNames());
    LongPoseBenchmarkOptions pose_options;
    LongPointmapBenchmarkOptions pointmap_options;
    if (pose) {
      pose_options = LongPoseBenchmarkPreset(request.benchmark);
      load(pose_options);
    } else {
      pointmap_options = LongPointmapBenchmarkPreset(request.benchmark);
      load(pointmap_options);
    }
    // --plan-only: each length's frame lists; --checkpoint: one reconstruction per length.
    auto hook = [&](const LongSequenceStage& stage) {
      if (request.plan_only) {
        printed << "## " << stage.tag << "\n\n";
        if (!stage.too_short.empty()) {
          printed << "left out (fewer than " << stage.length << " frames):";
          for (const auto& t : stage.too_short) printed << " " << t;
          printed << "\n\n";
        }
      }
      return prepare(stage.dataset, stage.params, stage.sequences, stage.select, request.out + "/plan/" + stage.tag,
                     predictions + "/" + stage.tag);
    };
    const LongSequenceResult sweep =
        pose ? RunLongPoseSweep(request.benchmark, pose_options, request.root, predictions, request.out, hook)
             : RunLongPointmapSweep(request.benchmark, pointmap_options, request.root, predictions, request.out, hook);
    if (request.plan_only) return printed.str();
    WriteLongSequenceResult(sweep, request.out);
    return LongSequenceMarkdown(sweep);
  }
  if (is_one_of(request.benchmark, PointmapBenchmarkNames())) {
    PointmapBenchmarkOptions options = PointmapBenchmarkPreset(request.benchmark);
    load(options);
    if (!prepare(options.dataset, options.dataset_params, options.sequences,
                 [options](const SequencePtr& s) { return PointmapBenchmarkFrames(s, options); },
                 request.out + "/plan", predictions)) {
      return printed.str();
    }
    const PointmapBenchmarkResult result = RunPointmapBenchmark(request.benchmark, options, request.root, predictions);
    WritePointmapBenchmarkResult(result, request.out);
    return PointmapBenchmarkMarkdown(result);
  }
  if (is_one_of(request.benchmark, DepthBenchmarkNames())) {
    DepthBenchmarkOptions options = DepthBenchmarkPreset(request.benchmark);
    load(options);
    if (!prepare(options.dataset, options.dataset_params, options.sequences, {}, request.out + "/plan", predictions)) {
      return printed.str();
    }
    const DepthBenchmarkResult result = RunDepthBenchmark(request.benchmark, options, request.root, predictions);
    WriteDepthBenchmarkResult(result, request.out);
    return DepthBenchmarkMarkdown(result);
  }
  PoseBenchmarkOptions options = PoseBenchmarkPreset(request.benchmark);  // InputError for unknown names
  load(options);
  // A seeded subset (dl3dv_pose) is resolved once, so the plan, the runs and the scores agree.
  if (options.sample_sequences > 0) options.sequences = PoseBenchmarkSequenceList(options, request.root);
  if (!prepare(options.dataset, options.dataset_params, options.sequences, {}, request.out + "/plan", predictions)) {
    return printed.str();
  }
  const PoseBenchmarkResult result = RunPoseBenchmark(request.benchmark, options, request.root, predictions);
  WritePoseBenchmarkResult(result, request.out);
  return PoseBenchmarkMarkdown(result);
}

}  // namespace rrr
