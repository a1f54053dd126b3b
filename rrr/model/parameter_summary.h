// rrr/model/parameter_summary: how many parameters a network holds, per submodule.
//
// Counts shapes only, never values, so it works on a network built on the meta device (no
// memory, no time) -- what `rrr model-info` does. Tied parameters (one tensor registered under
// several names, like DualDPT's aux LayerNorm) count once in the totals but appear under every
// name in the state-dict entry count, exactly as PyTorch's parameters() / state_dict() differ.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace torch::nn {
class Module;
}  // namespace torch::nn

namespace rrr {

struct ParameterGroup {
  std::string name;     // dotted module path, e.g. "head.scratch"
  int depth = 0;        // number of path components
  int64_t params = 0;   // elements of the distinct tensors under it
  int64_t tensors = 0;  // distinct tensors under it
};

struct ParameterSummary {
  std::vector<ParameterGroup> groups;  // every module path up to the requested depth, in order
  int64_t total_params = 0;            // elements of all distinct parameter tensors
  int64_t unique_tensors = 0;          // distinct parameter tensors
  int64_t state_dict_entries = 0;      // parameter names (tied tensors under each of their names)
};

// Groups parameters by their first 1..max_depth name components.
ParameterSummary SummarizeParameters(const torch::nn::Module& module, int max_depth);

// A readable table: one line per group, indented by depth, with counts and share of the total.
std::string ParameterSummaryTable(const ParameterSummary& summary);
// {"total_params": N, "unique_tensors": N, "state_dict_entries": N, "modules": [{"name", "params",
// "tensors"}, ...]} plus the given extra top-level string fields.
std::string ParameterSummaryJson(const ParameterSummary& summary,
                                 const std::vector<std::pair<std::string, std::string>>& extra_fields);

}  // namespace rrr
