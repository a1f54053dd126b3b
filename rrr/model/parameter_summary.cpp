// rrr/model/parameter_summary: parameter counts per submodule, by tensor identity.
#include "rrr/model/parameter_summary.h"

#include <torch/torch.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace rrr {
namespace {

std::vector<std::string> SplitName(const std::string& name) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(name);
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

std::string WithThousands(int64_t n) {
  std::string digits = std::to_string(n);
  std::string out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

}  // namespace

ParameterSummary SummarizeParameters(const torch::nn::Module& module, int max_depth) {
  ParameterSummary summary;
  std::map<std::string, size_t> group_index;
  std::map<std::string, std::set<const void*>> group_seen;
  std::set<const void*> seen;
  for (const auto& item : module.named_parameters(/*recurse=*/true)) {
    // Identity of the tensor object: meta tensors have no data pointer, tied names share the impl.
    const void* id = item.value().unsafeGetTensorImpl();
    const int64_t n = item.value().numel();
    ++summary.state_dict_entries;
    if (seen.insert(id).second) {
      summary.total_params += n;
      ++summary.unique_tensors;
    }
    const std::vector<std::string> parts = SplitName(item.key());
    std::string path;
    for (int d = 0; d < max_depth && d + 1 < static_cast<int>(parts.size()); ++d) {
      path += (d == 0 ? "" : ".") + parts[d];
      auto it = group_index.find(path);
      if (it == group_index.end()) {
        it = group_index.emplace(path, summary.groups.size()).first;
        summary.groups.push_back({path, d + 1, 0, 0});
      }
      if (group_seen[path].insert(id).second) {
        summary.groups[it->second].params += n;
        ++summary.groups[it->second].tensors;
      }
    }
  }
  return summary;
}

std::string ParameterSummaryTable(const ParameterSummary& summary) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-44s %15s %8s %7s\n", "module", "parameters", "tensors", "share");
  out << line;
  for (const ParameterGroup& g : summary.groups) {
    const std::string label = std::string(2 * (g.depth - 1), ' ') + g.name;
    const double share = summary.total_params > 0 ? 100.0 * g.params / summary.total_params : 0.0;
    std::snprintf(line, sizeof(line), "%-44s %15s %8lld %6.2f%%\n", label.c_str(), WithThousands(g.params).c_str(),
                  static_cast<long long>(g.tensors), share);
    out << line;
  }
  std::snprintf(line, sizeof(line), "%-44s %15s %8lld\n", "total (tied tensors once)",
                WithThousands(summary.total_params).c_str(), static_cast<long long>(summary.unique_tensors));
  out << line;
  out << "state-dict entries: " << summary.state_dict_entries << "\n";
  return out.str();
}

std::string ParameterSummaryJson(const ParameterSummary& summary,
                                 const std::vector<std::pair<std::string, std::string>>& extra_fields) {
  nlohmann::ordered_json j;
  for (const auto& [key, value] : extra_fields) j[key] = value;
  j["total_params"] = summary.total_params;
  j["unique_tensors"] = summary.unique_tensors;
  j["state_dict_entries"] = summary.state_dict_entries;
  nlohmann::ordered_json modules = nlohmann::ordered_json::array();
  for (const ParameterGroup& g : summary.groups) {
    modules.push_back({{"name", g.name}, {"params", g.params}, {"tensors", g.tensors}});
  }
  j["modules"] = modules;
  return j.dump(2);
}

}  // namespace rrr
