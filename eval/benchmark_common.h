// eval/benchmark_common: pieces every benchmark runner shares — opening the benchmark's dataset
// through the registry, checking the predictions folder, and fixed-decimal table cells.
#pragma once

#include <string>
#include <vector>

#include "data_loaders/dataset.h"

namespace rrr {

// Opens `dataset` at `root` with reader params and an optional sequence filter (empty = all).
DatasetPtr OpenBenchmarkDataset(const std::string& dataset, const std::string& root,
                                const std::vector<std::string>& params,
                                const std::vector<std::string>& sequences);

// InputError unless `dir` is a folder (one per-frame output folder per sequence).
void RequirePredictionsFolder(const std::string& dir);

// printf("%.*f"): the markdown tables' cells.
std::string FormatFixed(double value, int decimals);

}  // namespace rrr
