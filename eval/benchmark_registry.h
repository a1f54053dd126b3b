// eval/benchmark_registry: the benchmark families `rrr eval` runs, each registered once with its
// benchmark names, its runner and its headline metrics -- the benchmark side of what
// DatasetRegistry is for datasets. Families: pose (Sintel, TUM-dynamics, ScanNet, DL3DV), video
// depth, point maps, long-sequence pose and point maps, robustness (docs/benchmarks.md).
//
// A runner gets a BenchmarkContext: the request with the benchmark's own --set overrides (the
// reconstruct.* ones already split off), where the scored outputs are, and the steps every family
// shares (its options from preset + --config + --set; --plan-only frame lists or --checkpoint
// reconstructions before scoring). It returns the markdown `rrr eval` prints.
#pragma once

#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "eval/benchmark_common.h"
#include "eval/benchmark_run.h"
#include "eval/benchmark_sweep.h"
#include "rrr/core/options.h"

namespace rrr {

class BenchmarkContext {
 public:
  BenchmarkContext(const BenchmarkRunRequest& request, std::string predictions);

  const BenchmarkRunRequest& request() const { return request_; }
  bool from_checkpoint() const { return !request_.reconstruct.checkpoint.empty(); }
  // The per-frame outputs that are scored: --predictions, or OUT/predictions for --checkpoint runs.
  const std::string& predictions() const { return predictions_; }
  // What `rrr eval` prints before the results (the --plan-only frame lists).
  std::ostringstream& printed() { return printed_; }

  // The family's options: its preset, then --config, then --set; checked.
  template <class Options>
  void LoadOptions(Options& options) const {
    if (!request_.config.empty()) LoadOptionsFile(options, request_.config);
    ApplyOverrides(VisitOf(options), request_.overrides);
    options.Check();
  }
  // InputError unless the run has outputs to score (--predictions or --checkpoint) or only plans.
  void RequirePredictions() const;
  // The sequences' frames: with --plan-only written to plan_dir (returns false: stop); with
  // --checkpoint reconstructed into pred_dir first; then true.
  bool Prepare(const std::string& dataset, const std::vector<std::string>& params,
               const std::vector<std::string>& sequences, const BenchmarkFrameSelection& select,
               const std::string& plan_dir, const std::string& pred_dir);

 private:
  const BenchmarkRunRequest& request_;
  std::string predictions_;
  std::ostringstream printed_;
};

struct BenchmarkFamily {
  std::string name;                                      // "pose", "video depth", ...
  std::function<std::vector<std::string>()> benchmarks;  // the names it runs, in --help order
  std::function<std::string(const std::string& benchmark, BenchmarkContext& context)> run;
  // The headline metrics of one of its results.json files (BenchmarkSummary).
  std::function<std::vector<SummaryValue>(const std::string& benchmark, const std::string& results_json)> summary;
};

// Every family, in the order `rrr eval --help` lists their benchmarks.
const std::vector<BenchmarkFamily>& BenchmarkFamilies();
// The family that runs `benchmark`; InputError naming it and listing every benchmark otherwise.
const BenchmarkFamily& BenchmarkFamilyOf(const std::string& benchmark);

}  // namespace rrr
