// rrr eval: runs one benchmark of the paper (docs/benchmarks.md, "Benchmark runners") over a
// dataset in its native layout and either a method's outputs in the per-frame layout
// (--predictions) or R^3 reconstructions it runs itself (--checkpoint, into <out>/predictions/),
// and writes per-sequence and per-dataset JSON plus a markdown table.
#include <algorithm>
#include <iostream>

#include "eval/benchmark_depth.h"
#include "eval/benchmark_long_sequence.h"
#include "eval/benchmark_pointmap.h"
#include "eval/benchmark_pose.h"
#include "eval/benchmark_reconstruct.h"
#include "eval/benchmark_robustness.h"
#include "rrr/cli/commands.h"
#include "rrr/core/error.h"
#include "rrr/core/options.h"

namespace rrr::cli {

void RegisterEval(CLI::App& app) {
  struct Args {
    std::string benchmark, root, predictions, out, config;
    std::vector<std::string> overrides;
    bool plan_only = false;
    BenchmarkReconstructOptions reconstruct;
  };
  auto args = std::make_shared<Args>();
  std::string names;
  for (const auto& n : PoseBenchmarkNames()) names += (names.empty() ? "" : ", ") + n;
  for (const auto& n : DepthBenchmarkNames()) names += ", " + n;
  for (const auto& n : PointmapBenchmarkNames()) names += ", " + n;
  for (const auto& n : LongPoseBenchmarkNames()) names += ", " + n;
  for (const auto& n : LongPointmapBenchmarkNames()) names += ", " + n;
  for (const auto& n : RobustnessBenchmarkNames()) names += ", " + n;
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Run a benchmark over a method's per-frame outputs (one folder per sequence: camera/NNNNNN.npz or "
      "trajectory.tum for pose, depth/NNNNNN.npy for video depth, both for point maps) or over R^3 "
      "reconstructions it runs itself (--checkpoint), with the peers' frame selections and metrics "
      "(docs/benchmarks.md)");
  cmd->add_option("--benchmark", args->benchmark, "benchmark name: " + names)->required();
  cmd->add_option("--root", args->root, "dataset root in its native layout (docs/benchmarks.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--predictions", args->predictions,
                  "folder with one per-frame output folder per sequence, named like the dataset's sequences")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", args->out, "output folder: results.json, results.md, <sequence>/metrics.json, gt.tum, est.tum")
      ->required();
  cmd->add_option("--config", args->config,
                  "YAML over the benchmark's built-in options (configs/eval/<benchmark>.yaml holds them)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", args->overrides,
                  "option override name=value (e.g. metrics.align=se3), repeatable; names starting with "
                  "'reconstruct.' set the --checkpoint runs' reconstruct options (reconstruct.input.size=518, "
                  "reconstruct.stream.keyframes.novelty_threshold=0.99)");
  cmd->add_option("--checkpoint", args->reconstruct.checkpoint,
                  "instead of --predictions: run the R^3 reconstruction of this checkpoint on every sequence of "
                  "the benchmark's subset into <out>/predictions/<sequence>/ and score those outputs")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model-config", args->reconstruct.model_config,
                  "--checkpoint: model config (YAML/JSON) for another architecture; default R^3-Large")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mode", args->reconstruct.mode, "--checkpoint: stream or full")
      ->check(CLI::IsMember({"stream", "full"}))
      ->capture_default_str();
  cmd->add_option("--preset", args->reconstruct.preset, "--checkpoint: stream preset name or YAML file")
      ->capture_default_str();
  cmd->add_flag("--plan-only", args->plan_only,
                "only write which frames the benchmark evaluates, in output order: <out>/plan/<sequence>.txt "
                "(long-sequence benchmarks: <out>/plan/n<N>/<sequence>.txt); robustness benchmarks: the seeded "
                "streams <out>/streams/<scene>/n<N>/trial_<t>.txt (run the method on them, then rerun with "
                "--predictions holding <scene>/n<N>/trial_<t>/decisions.txt)");
  cmd->callback([args] {
    // --set reconstruct.<name>=value goes to the reconstruction, the rest to the benchmark.
    const std::string prefix = "reconstruct.";
    std::vector<std::string> benchmark_overrides;
    for (const std::string& o : args->overrides) {
      if (o.compare(0, prefix.size(), prefix) == 0) {
        args->reconstruct.overrides.push_back(o.substr(prefix.size()));
      } else {
        benchmark_overrides.push_back(o);
      }
    }
    args->overrides = benchmark_overrides;
    const bool from_checkpoint = !args->reconstruct.checkpoint.empty();
    if (from_checkpoint && !args->predictions.empty()) {
      throw InputError("argument", "--predictions", "given together with --checkpoint", "one of the two");
    }
    if (!from_checkpoint && !args->reconstruct.overrides.empty()) {
      throw InputError("argument", "--set " + prefix + "...", "given without --checkpoint", "--checkpoint FILE");
    }
    auto is_one_of = [](const std::string& name, const std::vector<std::string>& names) {
      return std::find(names.begin(), names.end(), name) != names.end();
    };
    auto load = [&](auto& options) {
      if (!args->config.empty()) LoadOptionsFile(options, args->config);
      ApplyOverrides(VisitOf(options), args->overrides);
      options.Check();
    };
    if (is_one_of(args->benchmark, RobustnessBenchmarkNames())) {
      RobustnessBenchmarkOptions options = RobustnessBenchmarkPreset(args->benchmark);
      load(options);
      const std::vector<PlannedStream> streams = PlanRobustnessStreams(options, args->root);
      WriteRobustnessStreams(streams, args->out);
      if (args->plan_only) return;
      std::string decisions = args->predictions;
      if (from_checkpoint) {  // each stream reconstructed; its keyframes.json holds the decisions
        decisions = args->out + "/predictions";
        ReconstructRobustnessStreams(streams, args->reconstruct, decisions);
      }
      if (decisions.empty()) throw InputError("argument", "--predictions", "missing", "a decisions folder or --checkpoint");
      const RobustnessBenchmarkResult result = RunRobustnessBenchmark(args->benchmark, options, args->root, decisions);
      WriteRobustnessBenchmarkResult(result, args->out);
      std::cout << RobustnessBenchmarkMarkdown(result);
      return;
    }
    if (!args->plan_only && args->predictions.empty() && !from_checkpoint) {
      throw InputError("argument", "--predictions", "missing", "a predictions folder or --checkpoint");
    }
    // The frames of every sequence: --plan-only writes them to <plan_dir>; --checkpoint
    // reconstructs them into <pred_dir>. Returns false when the caller should stop (--plan-only).
    auto prepare = [&](const std::string& dataset, const std::vector<std::string>& params,
                       const std::vector<std::string>& sequences, const BenchmarkFrameSelection& select,
                       const std::string& plan_dir, const std::string& pred_dir) {
      if (args->plan_only) {
        std::cout << "frames of " << args->benchmark << " (lists in " << plan_dir << "):\n\n"
                  << WriteFramePlan(PlanBenchmarkFrames(dataset, args->root, params, sequences, select), plan_dir)
                  << "\n";
        return false;
      }
      if (from_checkpoint) {
        ReconstructBenchmarkSequences(dataset, args->root, params, sequences, args->reconstruct, pred_dir, select);
      }
      return true;
    };
    const std::string predictions = from_checkpoint ? args->out + "/predictions" : args->predictions;
    if (is_one_of(args->benchmark, LongPoseBenchmarkNames()) ||
        is_one_of(args->benchmark, LongPointmapBenchmarkNames())) {
      const bool pose = is_one_of(args->benchmark, LongPoseBenchmarkNames());
      LongPoseBenchmarkOptions pose_options;
      LongPointmapBenchmarkOptions pointmap_options;
      if (pose) {
        pose_options = LongPoseBenchmarkPreset(args->benchmark);
        load(pose_options);
      } else {
        pointmap_options = LongPointmapBenchmarkPreset(args->benchmark);
        load(pointmap_options);
      }
      // --plan-only: each length's frame lists; --checkpoint: one reconstruction per length.
      auto hook = [&](const LongSequenceStage& stage) {
        if (args->plan_only) {
          std::cout << "## " << stage.tag << "\n\n";
          if (!stage.too_short.empty()) {
            std::cout << "left out (fewer than " << stage.length << " frames):";
            for (const auto& t : stage.too_short) std::cout << " " << t;
            std::cout << "\n\n";
          }
        }
        return prepare(stage.dataset, stage.params, stage.sequences, stage.select, args->out + "/plan/" + stage.tag,
                       predictions + "/" + stage.tag);
      };
      const LongSequenceResult sweep =
          pose ? RunLongPoseSweep(args->benchmark, pose_options, args->root, predictions, args->out, hook)
               : RunLongPointmapSweep(args->benchmark, pointmap_options, args->root, predictions, args->out, hook);
      if (args->plan_only) return;
      WriteLongSequenceResult(sweep, args->out);
      std::cout << LongSequenceMarkdown(sweep);
      return;
    }
    if (is_one_of(args->benchmark, PointmapBenchmarkNames())) {
      PointmapBenchmarkOptions options = PointmapBenchmarkPreset(args->benchmark);
      load(options);
      if (!prepare(options.dataset, options.dataset_params, options.sequences,
                   [options](const SequencePtr& s) { return PointmapBenchmarkFrames(s, options); },
                   args->out + "/plan", predictions)) {
        return;
      }
      const PointmapBenchmarkResult result = RunPointmapBenchmark(args->benchmark, options, args->root, predictions);
      WritePointmapBenchmarkResult(result, args->out);
      std::cout << PointmapBenchmarkMarkdown(result);
      return;
    }
    if (is_one_of(args->benchmark, DepthBenchmarkNames())) {
      DepthBenchmarkOptions options = DepthBenchmarkPreset(args->benchmark);
      load(options);
      if (!prepare(options.dataset, options.dataset_params, options.sequences, {}, args->out + "/plan", predictions)) {
        return;
      }
      const DepthBenchmarkResult result = RunDepthBenchmark(args->benchmark, options, args->root, predictions);
      WriteDepthBenchmarkResult(result, args->out);
      std::cout << DepthBenchmarkMarkdown(result);
      return;
    }
    PoseBenchmarkOptions options = PoseBenchmarkPreset(args->benchmark);  // InputError for unknown names
    load(options);
    // A seeded subset (dl3dv_pose) is resolved once, so the plan, the runs and the scores agree.
    if (options.sample_sequences > 0) options.sequences = PoseBenchmarkSequenceList(options, args->root);
    if (!prepare(options.dataset, options.dataset_params, options.sequences, {}, args->out + "/plan", predictions)) {
      return;
    }
    const PoseBenchmarkResult result = RunPoseBenchmark(args->benchmark, options, args->root, predictions);
    WritePoseBenchmarkResult(result, args->out);
    std::cout << PoseBenchmarkMarkdown(result);
  });
}

}  // namespace rrr::cli
