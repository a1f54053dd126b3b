// eval/benchmark_run: `rrr eval --benchmark` as a library call (see the header).
#include "eval/benchmark_run.h"

#include "eval/benchmark_registry.h"
#include "rrr/core/error.h"

namespace rrr {

std::vector<std::string> BenchmarkNames() {
  std::vector<std::string> all;
  for (const BenchmarkFamily& family : BenchmarkFamilies()) {
    const std::vector<std::string> names = family.benchmarks();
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
  const BenchmarkFamily& family = BenchmarkFamilyOf(request.benchmark);
  BenchmarkContext context(request, from_checkpoint ? request.out + "/predictions" : request.predictions);
  return family.run(request.benchmark, context);
}

}  // namespace rrr
