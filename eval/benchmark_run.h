// eval/benchmark_run: one benchmark run as `rrr eval --benchmark NAME` makes it -- the runner's
// built-in options, then --config, then --set; --plan-only frame lists; --checkpoint runs of R^3
// into OUT/predictions (eval/benchmark_reconstruct.h) or a --predictions folder; then the scores in
// OUT/results.{json,md} (docs/benchmarks.md, "Benchmark runners").
#pragma once

#include <string>
#include <vector>

#include "eval/benchmark_reconstruct.h"

namespace rrr {

struct BenchmarkRunRequest {
  std::string benchmark;                    // a name of BenchmarkNames()
  std::string root;                         // the dataset in its native layout
  std::string predictions;                  // per-frame outputs of a method (or reconstruct.checkpoint)
  std::string out;                          // results.json, results.md, per-sequence files
  std::string config;                       // YAML over the built-in options (empty = none)
  std::vector<std::string> overrides;       // benchmark options, name=value; "reconstruct.<name>=value"
                                            // entries go to the --checkpoint runs' reconstruct options
  bool plan_only = false;                   // only the frame lists / robustness streams
  BenchmarkReconstructOptions reconstruct;  // checkpoint set: reconstruct every sequence first
};

// Every benchmark name, in the order `rrr eval --help` lists them.
std::vector<std::string> BenchmarkNames();

// Runs `request` and returns the markdown the command prints (the results table, or the plan).
// InputError for a bad combination (both --predictions and --checkpoint, neither, reconstruct.*
// overrides without a checkpoint) or an unknown benchmark.
std::string RunBenchmarkRequest(BenchmarkRunRequest request);

}  // namespace rrr
