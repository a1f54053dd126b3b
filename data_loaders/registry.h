// data_loaders/registry: datasets by name, so YAML configs and `rrr data-check --dataset NAME`
// can open any reader.
//
// Registration is explicit (builtin_datasets.cpp calls each reader's Register function) rather
// than through static initialisers, which a static library silently drops when nothing refers
// to the reader's object file.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "data_loaders/dataset.h"

namespace rrr {

class DatasetRegistry {
 public:
  using Factory = std::function<DatasetPtr(const DatasetOptions& options)>;

  // Throws Error if the name is taken (two readers must not claim one dataset).
  void Register(const std::string& name, const std::string& description, Factory factory);
  bool Contains(const std::string& name) const;
  std::vector<std::string> Names() const;  // sorted
  const std::string& Description(const std::string& name) const;
  // options.Check(), then the factory; InputError("option", "name", ...) for an unknown name.
  DatasetPtr Open(const DatasetOptions& options) const;

  // The registry holding every built-in reader (filled on first use).
  static const DatasetRegistry& Builtin();

 private:
  struct Entry {
    std::string description;
    Factory factory;
  };
  std::map<std::string, Entry> entries_;
};

// Convenience: DatasetRegistry::Builtin().Open(options).
DatasetPtr OpenDataset(const DatasetOptions& options);

// Adds every reader of this library to `registry` (builtin_datasets.cpp).
void RegisterBuiltinDatasets(DatasetRegistry& registry);

}  // namespace rrr
