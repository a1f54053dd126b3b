// rrr eval: runs one benchmark of the paper (docs/benchmarks.md, "Benchmark runners") over a
// dataset in its native layout and either a method's outputs in the per-frame layout
// (--predictions) or R^3 reconstructions it runs itself (--checkpoint, into <out>/predictions/),
// and writes per-sequence and per-dataset JSON plus a markdown table; or, with --table, every
// benchmark of one table of the paper beside its published R^3 row (eval/paper_tables.h).
#include <iostream>

#include "eval/benchmark_run.h"
#include "eval/benchmark_sweep.h"
#include "eval/paper_tables.h"
#include "rrr/cli/commands.h"
#include "rrr/core/error.h"

namespace rrr::cli {

void RegisterEval(CLI::App& app) {
  struct Args {
    std::string table, sweep;
    BenchmarkRunRequest run;
  };
  auto args = std::make_shared<Args>();
  std::string names, tables;
  for (const auto& n : BenchmarkNames()) names += (names.empty() ? "" : ", ") + n;
  for (const auto& n : PaperTableNames()) tables += (tables.empty() ? "" : ", ") + n;
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Run a benchmark over a method's per-frame outputs (one folder per sequence: camera/NNNNNN.npz or "
      "trajectory.tum for pose, depth/NNNNNN.npy for video depth, both for point maps) or over R^3 "
      "reconstructions it runs itself (--checkpoint), with the peers' frame selections and metrics and the "
      "paper's protocol as defaults; or every benchmark of one of the paper's tables (--table) "
      "(docs/benchmarks.md)");
  cmd->add_option("--benchmark", args->run.benchmark, "benchmark name: " + names);
  cmd->add_option("--table", args->table,
                  "instead of --benchmark, a table of the paper: " + tables +
                      "; --root then holds one folder per dataset (sintel, tum, scannet, bonn, kitti, 7scenes, nrgbd, "
                      "dl3dv, eth3d, robustnerf; absent ones are skipped) and OUT gets table.md / table.json");
  cmd->add_option("--root", args->run.root, "dataset root in its native layout (docs/benchmarks.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--predictions", args->run.predictions,
                  "folder with one per-frame output folder per sequence, named like the dataset's sequences "
                  "(--table: PRED/<row>/<benchmark>/, row 'run' for the main tables)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", args->run.out,
                  "output folder: results.json, results.md, <sequence>/metrics.json, gt.tum, est.tum")
      ->required();
  cmd->add_option("--config", args->run.config,
                  "YAML over the benchmark's built-in options (configs/eval/<benchmark>.yaml holds them; "
                  "configs/eval/cut3r/ the CUT3R code's protocol)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", args->run.overrides,
                  "option override name=value (e.g. metrics.align=se3), repeatable; names starting with "
                  "'reconstruct.' set the --checkpoint runs' reconstruct options (reconstruct.input.size=518, "
                  "reconstruct.stream.keyframes.novelty_threshold=0.99); --table takes reconstruct.* ones only");
  cmd->add_option("--checkpoint", args->run.reconstruct.checkpoint,
                  "instead of --predictions: run the R^3 reconstruction of this checkpoint on every sequence of "
                  "the benchmark's subset into <out>/predictions/<sequence>/ and score those outputs")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model-config", args->run.reconstruct.model_config,
                  "--checkpoint: model config (YAML/JSON) for another architecture; default R^3-Large")
      ->check(CLI::ExistingFile);
  AddEnumOption(cmd, "--mode", args->run.reconstruct.mode, ReconstructionModeNames(), "--checkpoint: stream or full");
  cmd->add_option("--preset", args->run.reconstruct.preset,
                  "--checkpoint: stream preset name or YAML file; default the paper's protocol for the benchmark: "
                  "paper-single-pass (no outlier gate, no resets) for dl3dv_pose and the *_long benchmarks, paper "
                  "for the others");
  cmd->add_option(
      "--sweep", args->sweep,
      "with --benchmark: run it once per value of one option, option=v1,v2,... (a benchmark option or "
      "reconstruct.<name>, e.g. reconstruct.stream.aggregation.top_k=1,5,10,0), into OUT/<option>=<value>/, "
      "and write OUT/sweep.md / sweep.json: one row per value");
  cmd->add_flag("--plan-only", args->run.plan_only,
                "only write which frames the benchmark evaluates, in output order: <out>/plan/<sequence>.txt "
                "(long-sequence benchmarks: <out>/plan/n<N>/<sequence>.txt); robustness benchmarks: the seeded "
                "streams <out>/streams/<scene>/n<N>/trial_<t>.txt (run the method on them, then rerun with "
                "--predictions holding <scene>/n<N>/trial_<t>/decisions.txt)");
  cmd->callback([args] {
    if (args->table.empty() == args->run.benchmark.empty()) {
      throw InputError("argument", "--benchmark / --table", args->table.empty() ? "neither given" : "both given",
                       "one of the two");
    }
    if (args->table.empty()) {
      if (!args->sweep.empty()) {
        const SweepSpec sweep = ParseSweep(args->sweep);
        std::cout << SweepMarkdown(args->run.benchmark, sweep, RunBenchmarkSweep(args->run, sweep));
        return;
      }
      std::cout << RunBenchmarkRequest(args->run);
      return;
    }
    if (!args->sweep.empty()) throw InputError("argument", "--sweep", "given with --table", "--benchmark");
    PaperTableRequest request;
    request.table = args->table;
    request.root = args->run.root;
    request.predictions = args->run.predictions;
    request.out = args->run.out;
    request.reconstruct = args->run.reconstruct;
    const std::string prefix = "reconstruct.";
    for (const std::string& o : args->run.overrides) {
      if (o.compare(0, prefix.size(), prefix) != 0) {
        throw InputError("argument", "--set " + o,
                         "a benchmark option with --table (its runs use the paper's protocol)",
                         "reconstruct.<name>=value, or --benchmark for one benchmark with other options");
      }
      request.reconstruct.overrides.push_back(o.substr(prefix.size()));
    }
    if (args->run.plan_only || !args->run.config.empty()) {
      throw InputError("argument", args->run.plan_only ? "--plan-only" : "--config", "given with --table",
                       "--benchmark for one benchmark's plan or config");
    }
    std::cout << PaperTableMarkdown(RunPaperTable(request));
  });
}

}  // namespace rrr::cli
