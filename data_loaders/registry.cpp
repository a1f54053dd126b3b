// data_loaders/registry: the name -> reader table.
#include "data_loaders/registry.h"

#include "rrr/core/error.h"

namespace rrr {

void DatasetRegistry::Register(const std::string& name, const std::string& description, Factory factory) {
  RRR_CHECK(!name.empty() && factory) << "dataset registration needs a name and a factory";
  RRR_CHECK(entries_.count(name) == 0) << "dataset '" << name << "' registered twice";
  entries_[name] = Entry{description, std::move(factory)};
}

bool DatasetRegistry::Contains(const std::string& name) const { return entries_.count(name) > 0; }

std::vector<std::string> DatasetRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, entry] : entries_) names.push_back(name);
  return names;
}

const std::string& DatasetRegistry::Description(const std::string& name) const {
  const auto it = entries_.find(name);
  RRR_CHECK(it != entries_.end()) << "unknown dataset " << name;
  return it->second.description;
}

DatasetPtr DatasetRegistry::Open(const DatasetOptions& options) const {
  options.Check();
  const auto it = entries_.find(options.name);
  if (it == entries_.end()) {
    std::string list;
    for (const auto& [name, entry] : entries_) list += (list.empty() ? "" : ", ") + name;
    throw InputError("option", "name", "unknown dataset '" + options.name + "'", "one of: " + list);
  }
  DatasetPtr dataset = it->second.factory(options);
  RRR_CHECK(dataset != nullptr) << "factory of " << options.name << " returned null";
  return dataset;
}

const DatasetRegistry& DatasetRegistry::Builtin() {
  static const DatasetRegistry registry = [] {
    DatasetRegistry r;
    RegisterBuiltinDatasets(r);
    return r;
  }();
  return registry;
}

DatasetPtr OpenDataset(const DatasetOptions& options) { return DatasetRegistry::Builtin().Open(options); }

}  // namespace rrr
