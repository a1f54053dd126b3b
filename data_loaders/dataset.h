// data_loaders/dataset: the interface every dataset reader implements, and its options.
//
// A Dataset is opened on a root folder (the dataset's raw release layout, docs/datasets.md) and
// a split; it lists its sequences cheaply and opens one on demand (parsing its pose and
// calibration files, not its images). Readers validate what they parse: a missing or malformed
// file is an InputError naming the file, the line or field, and what was expected.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "data_loaders/sequence.h"
#include "rrr/core/options.h"

namespace rrr {

// How a dataset is opened; YAML configs name datasets with these fields (configs/data/).
struct DatasetOptions {
  std::string name;                    // registry name, e.g. "tum_rgbd" (DatasetRegistry::Names())
  std::string root;                    // dataset root folder (readers check it; "synthetic" needs none)
  std::string split = "test";          // "train" / "test" / ...; which values exist is per dataset
  std::vector<std::string> sequences;  // restrict to these sequence names (empty = all)
  // Reader-specific settings as "key=value" (e.g. "camera=left", "subset=90"); each reader
  // documents its keys in its header and rejects unknown ones.
  std::vector<std::string> params;

  void Visit(OptionVisitor& v);
  void Check() const;
  // Value of a "key=value" entry of params, or `fallback` when absent.
  std::string Param(const std::string& key, const std::string& fallback = "") const;
  // The value as an integer / number; InputError("option", "params.<key>") when it is not one or is
  // below `min_value`.
  int64_t IntParam(const std::string& key, int64_t fallback, int64_t min_value = INT64_MIN) const;
  double DoubleParam(const std::string& key, double fallback) const;
  // Throws InputError naming the entry unless every params key is in `known`.
  void RequireKnownParams(const std::vector<std::string>& known) const;
};

struct DatasetInfo {
  std::string name;         // registry name
  std::string description;  // one line: what it is and which split / subset is read
  bool metric = false;
  bool dynamic = false;
  bool has_depth = true;
  bool has_poses = true;
};

class Dataset {
 public:
  virtual ~Dataset() = default;
  virtual DatasetInfo Info() const = 0;
  // Sequence names in a stable (sorted or release) order, filtered by options.sequences.
  virtual std::vector<std::string> ListSequences() const = 0;
  // Parses the sequence's pose / calibration files; InputError for an unknown name.
  virtual SequencePtr OpenSequence(const std::string& name) const = 0;
};

using DatasetPtr = std::unique_ptr<Dataset>;

// Helper for readers: keeps the names listed in options.sequences (all when it is empty) and
// throws InputError for a requested name that is not in `available`.
std::vector<std::string> FilterSequences(const std::vector<std::string>& available, const DatasetOptions& options);

}  // namespace rrr
