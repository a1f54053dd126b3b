// data_loaders/dataset: dataset options and helpers shared by the readers.
#include "data_loaders/dataset.h"

#include <algorithm>

#include "rrr/core/error.h"
#include "rrr/io/text_format.h"

namespace rrr {

void DatasetOptions::Visit(OptionVisitor& v) {
  v.Field("name", name, "dataset registry name (see `rrr data-check --help` for the list)");
  v.Field("root", root, "dataset root folder, in the layout of docs/datasets.md");
  v.Field("split", split, "split to read (train, test, ...; per dataset)");
  v.Field("sequences", sequences, "read only these sequences (empty = all)");
  v.Field("params", params, "reader-specific key=value settings, documented per reader");
}

void DatasetOptions::Check() const {
  RequireOption(!name.empty(), "name", "is empty", "a dataset registry name");
  for (const std::string& p : params) {
    const auto eq = p.find('=');
    RequireOption(eq != std::string::npos && eq > 0, "params", "entry '" + p + "' is malformed", "key=value");
  }
}

std::string DatasetOptions::Param(const std::string& key, const std::string& fallback) const {
  for (const std::string& p : params) {
    const auto eq = p.find('=');
    if (eq != std::string::npos && p.compare(0, eq, key) == 0 && eq == key.size()) return p.substr(eq + 1);
  }
  return fallback;
}

int64_t DatasetOptions::IntParam(const std::string& key, int64_t fallback, int64_t min_value) const {
  const std::string text = Param(key);
  if (text.empty()) return fallback;
  int64_t value = 0;
  try {
    std::size_t used = 0;
    value = std::stoll(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw InputError("option", "params." + key, "'" + text + "' is not an integer", "an integer");
  }
  if (value < min_value) {
    throw InputError("option", "params." + key, std::to_string(value) + " is too small",
                     ">= " + std::to_string(min_value));
  }
  return value;
}

double DatasetOptions::DoubleParam(const std::string& key, double fallback) const {
  const std::string text = Param(key);
  if (text.empty()) return fallback;
  return ParseDouble(text, "option", "params." + key);
}

void DatasetOptions::RequireKnownParams(const std::vector<std::string>& known) const {
  for (const std::string& p : params) {
    const std::string key = p.substr(0, p.find('='));
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError("option", "params", "unknown key '" + key + "' for dataset " + name,
                       known.empty() ? "no params" : "one of: " + list);
    }
  }
}

std::vector<std::string> FilterSequences(const std::vector<std::string>& available, const DatasetOptions& options) {
  if (options.sequences.empty()) return available;
  for (const std::string& want : options.sequences) {
    if (std::find(available.begin(), available.end(), want) == available.end()) {
      throw InputError(options.root, "sequences", "sequence '" + want + "' not found in dataset " + options.name,
                       "one of the " + std::to_string(available.size()) + " sequences under the root");
    }
  }
  std::vector<std::string> kept;
  for (const std::string& name : available) {
    if (std::find(options.sequences.begin(), options.sequences.end(), name) != options.sequences.end()) {
      kept.push_back(name);
    }
  }
  return kept;
}

}  // namespace rrr
