#include "eval/benchmark_common.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/text_format.h"

namespace rrr {

DatasetPtr OpenBenchmarkDataset(const std::string& dataset, const std::string& root,
                                const std::vector<std::string>& params, const std::vector<std::string>& sequences) {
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

std::vector<PlannedSequence> PlanBenchmarkFrames(const std::string& dataset, const std::string& root,
                                                 const std::vector<std::string>& params,
                                                 const std::vector<std::string>& sequences,
                                                 const BenchmarkFrameSelection& select) {
  const DatasetPtr data = OpenBenchmarkDataset(dataset, root, params, sequences);
  std::vector<PlannedSequence> plan;
  for (const std::string& name : data->ListSequences()) {
    const SequencePtr seq = select ? select(data->OpenSequence(name)) : data->OpenSequence(name);
    plan.push_back({name, seq->records()});
  }
  if (plan.empty()) throw InputError(root, "", "no sequences", "the dataset's layout (docs/benchmarks.md)");
  return plan;
}

std::string WriteFramePlan(const std::vector<PlannedSequence>& plan, const std::string& dir) {
  std::ostringstream md;
  md << "| sequence | frames | first | last |\n|---|---:|---|---|\n";
  for (const PlannedSequence& s : plan) {
    std::string text;
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const FrameRecord& r = s.frames[i];
      const auto image = r.files.find("image");
      text += std::to_string(i) + "\t" + r.name + "\t" + FormatDouble(r.timestamp) + "\t" +
              (image == r.files.end() ? std::string() : image->second) + "\n";
    }
    const std::string path = dir + "/" + s.name + ".txt";
    CreateDirectories(std::filesystem::path(path).parent_path().string());
    WriteFileAtomic(path, text);
    md << "| " << s.name << " | " << s.frames.size() << " | " << (s.frames.empty() ? "" : s.frames.front().name)
       << " | " << (s.frames.empty() ? "" : s.frames.back().name) << " |\n";
  }
  return md.str();
}

nlohmann::json ReadKeyframesEvents(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFileToString(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "", std::string("not JSON: ") + e.what(), "the keyframes.json of rrr reconstruct");
  }
  if (!j.is_object() || !j.contains("events") || !j["events"].is_array()) {
    throw InputError(path, "events", "missing or not an array", "the keyframes.json of rrr reconstruct");
  }
  return j["events"];
}

std::vector<int64_t> ReadOutputStreamFrames(const std::string& path) {
  std::vector<int64_t> frames;
  for (const nlohmann::json& e : ReadKeyframesEvents(path)) {
    if (!e.is_object() || e.value("type", "") != "frame") continue;
    if (!e.contains("output") || !e["output"].is_number_integer() || !e.contains("frame") ||
        !e["frame"].is_number_integer()) {
      throw InputError(path, "events", "a frame event without integer 'output' and 'frame'", "docs/outputs.md");
    }
    const int64_t output = e["output"].get<int64_t>();
    if (output != static_cast<int64_t>(frames.size())) {
      throw InputError(path, "events",
                       "output " + std::to_string(output) + " follows output " +
                           std::to_string(static_cast<int64_t>(frames.size()) - 1),
                       "outputs numbered 0, 1, 2, ... in stream order");
    }
    frames.push_back(e["frame"].get<int64_t>());
  }
  return frames;
}

std::string FormatFixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  return buf;
}

}  // namespace rrr
