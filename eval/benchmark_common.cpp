#include "eval/benchmark_common.h"

#include <cstdio>
#include <filesystem>

#include "data_loaders/registry.h"
#include "rrr/core/error.h"

namespace rrr {

DatasetPtr OpenBenchmarkDataset(const std::string& dataset, const std::string& root,
                                const std::vector<std::string>& params,
                                const std::vector<std::string>& sequences) {
  DatasetOptions d;
  d.name = dataset;
  d.root = root;
  d.params = params;
  d.sequences = sequences;
  return OpenDataset(d);
}

void RequirePredictionsFolder(const std::string& dir) {
  if (!std::filesystem::is_directory(dir)) {
    throw InputError(dir, "", "is not a folder", "one per-frame output folder per sequence");
  }
}

std::string FormatFixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  return buf;
}

}  // namespace rrr
