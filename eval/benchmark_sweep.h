// eval/benchmark_sweep: `rrr eval --benchmark NAME --sweep option=v1,v2,...` -- the paper's ablation
// sweeps (top-K, the novelty threshold tau, PGO on / off, ...) as one command: the benchmark once per
// value, into OUT/<option>=<value>/, then one markdown table (OUT/sweep.md, OUT/sweep.json) with a
// row per value and the benchmark's summary metrics as columns.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "eval/benchmark_run.h"

namespace rrr {

// The headline metrics of a benchmark's results.json, in table order: pose ATE / RPE-T / RPE-R
// (dl3dv_pose: ATE-norm / ATE / Rot RMSE), video depth Abs Rel / delta<1.25, point maps Acc / Comp /
// NC, long-sequence benchmarks one column per evaluated length (ATE, or Acc / Comp / NC),
// robustness SR / BFS / ATE means over the settings. A metric the file lacks has present = false.
struct SummaryValue {
  std::string header;
  bool present = false;
  double value = 0.0;
  int decimals = 3;
};
std::vector<SummaryValue> BenchmarkSummary(const std::string& benchmark, const std::string& results_json_text);

struct SweepSpec {
  std::string option;               // a benchmark option or reconstruct.<name> (as --set takes it)
  std::vector<std::string> values;  // scalar values
};
// "reconstruct.stream.aggregation.top_k=1,5,10,0" -> option and values; InputError naming --sweep
// for a missing '=', an empty value or a list value ('[').
SweepSpec ParseSweep(const std::string& text);

struct SweepRow {
  std::string value;
  std::string out_dir;
  std::vector<SummaryValue> summary;
};

// Runs `request` once per value (each with option=value appended to its overrides; with
// request.predictions, that value's predictions are read from PRED/<option>=<value>/) and writes
// OUT/sweep.md and OUT/sweep.json. Returns the rows.
std::vector<SweepRow> RunBenchmarkSweep(const BenchmarkRunRequest& request, const SweepSpec& sweep);
std::string SweepMarkdown(const std::string& benchmark, const SweepSpec& sweep, const std::vector<SweepRow>& rows);

}  // namespace rrr
