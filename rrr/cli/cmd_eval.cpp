// rrr eval: runs one benchmark of the paper (docs/benchmarks.md, "Benchmark runners") over a
// dataset in its native layout and a method's outputs in the per-frame layout, and writes
// per-sequence and per-dataset JSON plus a markdown table.
#include <algorithm>
#include <iostream>

#include "eval/benchmark_depth.h"
#include "eval/benchmark_pose.h"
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
  };
  auto args = std::make_shared<Args>();
  std::string names;
  for (const auto& n : PoseBenchmarkNames()) names += (names.empty() ? "" : ", ") + n;
  for (const auto& n : DepthBenchmarkNames()) names += ", " + n;
  for (const auto& n : RobustnessBenchmarkNames()) names += ", " + n;
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Run a benchmark over a method's per-frame outputs (one folder per sequence: camera/NNNNNN.npz or "
      "trajectory.tum for pose, depth/NNNNNN.npy for video depth) with the peers' frame selections and metrics "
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
  cmd->add_option("--set", args->overrides, "option override name=value (e.g. metrics.align=se3), repeatable");
  cmd->add_flag("--plan-only", args->plan_only,
                "robustness benchmarks: only write the seeded streams to <out>/streams/<scene>/n<N>/trial_<t>.txt "
                "(run the method on them, then rerun with --predictions holding <scene>/n<N>/trial_<t>/decisions.txt)");
  cmd->callback([args] {
    const auto& robust_names = RobustnessBenchmarkNames();
    if (std::find(robust_names.begin(), robust_names.end(), args->benchmark) != robust_names.end()) {
      RobustnessBenchmarkOptions options = RobustnessBenchmarkPreset(args->benchmark);
      if (!args->config.empty()) LoadOptionsFile(options, args->config);
      ApplyOverrides(VisitOf(options), args->overrides);
      options.Check();
      WriteRobustnessStreams(PlanRobustnessStreams(options, args->root), args->out);
      if (args->plan_only) return;
      if (args->predictions.empty()) throw InputError("argument", "--predictions", "missing", "a decisions folder");
      const RobustnessBenchmarkResult result =
          RunRobustnessBenchmark(args->benchmark, options, args->root, args->predictions);
      WriteRobustnessBenchmarkResult(result, args->out);
      std::cout << RobustnessBenchmarkMarkdown(result);
      return;
    }
    if (args->predictions.empty()) throw InputError("argument", "--predictions", "missing", "a predictions folder");
    const auto& depth_names = DepthBenchmarkNames();
    if (std::find(depth_names.begin(), depth_names.end(), args->benchmark) != depth_names.end()) {
      DepthBenchmarkOptions options = DepthBenchmarkPreset(args->benchmark);
      if (!args->config.empty()) LoadOptionsFile(options, args->config);
      ApplyOverrides(VisitOf(options), args->overrides);
      options.Check();
      const DepthBenchmarkResult result = RunDepthBenchmark(args->benchmark, options, args->root, args->predictions);
      WriteDepthBenchmarkResult(result, args->out);
      std::cout << DepthBenchmarkMarkdown(result);
      return;
    }
    PoseBenchmarkOptions options = PoseBenchmarkPreset(args->benchmark);  // InputError for unknown names
    if (!args->config.empty()) LoadOptionsFile(options, args->config);
    ApplyOverrides(VisitOf(options), args->overrides);
    options.Check();
    const PoseBenchmarkResult result = RunPoseBenchmark(args->benchmark, options, args->root, args->predictions);
    WritePoseBenchmarkResult(result, args->out);
    std::cout << PoseBenchmarkMarkdown(result);
  });
}

}  // namespace rrr::cli
