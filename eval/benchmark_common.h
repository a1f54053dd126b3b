// eval/benchmark_common: pieces every benchmark runner shares — opening the benchmark's dataset
// through the registry, checking the predictions folder, fixed-decimal table cells, and the frame
// plan that --plan-only writes (which frames of which sequence a benchmark evaluates).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "data_loaders/dataset.h"

namespace rrr {

// Opens `dataset` at `root` with reader params and an optional sequence filter (empty = all).
DatasetPtr OpenBenchmarkDataset(const std::string& dataset, const std::string& root,
                                const std::vector<std::string>& params, const std::vector<std::string>& sequences);

// InputError unless `dir` is a folder (one per-frame output folder per sequence).
void RequirePredictionsFolder(const std::string& dir);

// The stream frame of every output index of a `rrr reconstruct` run, from the "frame" events
// ("output", "frame") of its keyframes.json (docs/outputs.md): element i is the stream frame
// whose outputs are NNNNNN = i. InputError naming the file for a malformed file or a gap in the
// output numbering.
std::vector<int64_t> ReadOutputStreamFrames(const std::string& keyframes_json);

// The parsed "events" array of a reconstruct keyframes.json (docs/outputs.md); InputError naming
// the file when it is not JSON or has no events array.
nlohmann::json ReadKeyframesEvents(const std::string& keyframes_json);

// printf("%.*f"): the markdown tables' cells.
std::string FormatFixed(double value, int decimals);

// Picks a benchmark's frames from a sequence as the reader opened it (e.g. the point-map
// keyframes); empty = the sequence as opened.
using BenchmarkFrameSelection = std::function<SequencePtr(const SequencePtr&)>;

// The frames a benchmark evaluates in one sequence, in output order (output NNNNNN = frames[N]).
struct PlannedSequence {
  std::string name;
  std::vector<FrameRecord> frames;
};

std::vector<PlannedSequence> PlanBenchmarkFrames(const std::string& dataset, const std::string& root,
                                                 const std::vector<std::string>& params,
                                                 const std::vector<std::string>& sequences,
                                                 const BenchmarkFrameSelection& select = {});

// Writes <dir>/<sequence>.txt per sequence -- one line per frame in output order:
// "output<TAB>name<TAB>timestamp<TAB>image file" -- atomically, and returns a markdown summary
// (sequence, frames, first and last frame name).
std::string WriteFramePlan(const std::vector<PlannedSequence>& plan, const std::string& dir);

}  // namespace rrr
