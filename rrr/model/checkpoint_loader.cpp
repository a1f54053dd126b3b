// rrr/model/checkpoint_loader: name mapping, tied and legacy keys, validation.
#include "rrr/model/checkpoint_loader.h"

#include <torch/torch.h>

#include <algorithm>
#include <functional>
#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/tensor_io.h"

namespace rrr {
namespace {

std::string ShapeString(const std::vector<int64_t>& shape) {
  std::ostringstream s;
  s << "[";
  for (size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
  s << "]";
  return s.str();
}

// The stored key a network name may be filled from when the file lacks it, or "".
std::string FallbackKey(const std::string& name) {
  static const std::regex kTiedAuxNorm(R"(^head\.scratch\.output_conv2_aux\.[123]\.2\.(weight|bias)$)");
  std::smatch m;
  if (std::regex_match(name, m, kTiedAuxNorm)) {
    return "head.scratch.output_conv2_aux.0.2." + m[1].str();
  }
  const std::string legacy = "cam_dec.fc_rel_conf_t.";
  if (name.compare(0, legacy.size(), legacy) == 0) {
    return "cam_dec.fc_rel_conf." + name.substr(legacy.size());
  }
  return "";
}

}  // namespace

namespace {

// The tensors one family's network has and the other's lacks. They may be absent from an
// initialisation file of the other family (LoadInitialization): R^3's relative pair head and its
// unused absolute FoV head; DA3's camera encoder (pose conditioning).
bool IsFamilySpecific(const std::string& name) {
  static const std::regex kFamilySpecific(
      R"(^(cam_dec\.(rel_backbone|fc_rel_t|fc_rel_qvec|fc_rel_conf|fc_rel_conf_t|fc_abs_fov)\.|cam_enc\.))");
  return std::regex_search(name, kFamilySpecific);
}

struct LoadResult {
  CheckpointLoadReport report;
  std::vector<std::string> loaded;   // network names filled, in network order
  std::vector<std::string> skipped;  // network names absent from the file and allowed to be
};

// Fills every network parameter from `path`; a parameter absent from the file is an error unless
// `may_be_absent(name)`, in which case it keeps its value.
LoadResult LoadMatching(torch::nn::Module& network, const std::string& configured_prefix, const std::string& path,
                        const std::function<bool(const std::string&)>& may_be_absent) {
  const SafetensorsReader reader(path);
  const auto params = network.named_parameters(/*recurse=*/true);

  // Detect the prefix: the candidate naming the most parameters; ties go to the configured one.
  std::vector<std::string> candidates = {configured_prefix};
  for (const char* p : {"model.", "da3.", "", "net.", "module.", "net.da3.", "net.model.", "module.da3.",
                        "module.model.", "net.module.", "net.module.da3.", "net.module.model."}) {
    if (std::find(candidates.begin(), candidates.end(), p) == candidates.end()) candidates.push_back(p);
  }
  std::string prefix = candidates.front();
  int64_t best = -1;
  for (const auto& candidate : candidates) {
    int64_t hits = 0;
    for (const auto& item : params) hits += reader.Find(candidate + item.key()) != nullptr ? 1 : 0;
    if (hits > best) {
      best = hits;
      prefix = candidate;
    }
  }

  LoadResult result;
  CheckpointLoadReport& report = result.report;
  report.prefix = prefix;
  std::vector<std::string> missing, mismatched;
  std::set<std::string> used;
  std::vector<std::pair<torch::Tensor, std::string>> plan;  // parameter, stored key
  for (const auto& item : params) {
    std::string key = prefix + item.key();
    if (reader.Find(key) == nullptr) {
      const std::string fallback = FallbackKey(item.key());
      if (!fallback.empty() && reader.Find(prefix + fallback) != nullptr) {
        key = prefix + fallback;
        report.aliased.push_back(item.key());
      } else if (may_be_absent && may_be_absent(item.key())) {
        result.skipped.push_back(item.key());
        continue;
      } else {
        missing.push_back(key);
        continue;
      }
    }
    const SafetensorsTensorInfo* info = reader.Find(key);
    if (info->shape != item.value().sizes().vec()) {
      mismatched.push_back(key + " is " + ShapeString(info->shape) + ", the network needs " +
                           ShapeString(item.value().sizes().vec()));
      continue;
    }
    used.insert(key);
    plan.emplace_back(item.value(), key);
    result.loaded.push_back(item.key());
  }
  if (!missing.empty() || !mismatched.empty()) {
    std::ostringstream problem;
    problem << missing.size() << " missing key(s) and " << mismatched.size() << " shape mismatch(es)";
    for (const auto& m : missing) problem << "\n  missing: " << m;
    for (const auto& m : mismatched) problem << "\n  shape mismatch: " << m;
    throw InputError(path, "state dict", problem.str(),
                     "a checkpoint of the architecture in the model config (prefix '" + prefix + "')");
  }

  torch::NoGradGuard no_grad;
  for (auto& [param, key] : plan) {
    const torch::Tensor value = LoadTensorF32(reader, key);
    param.copy_(value.to(param.dtype()));
    ++report.loaded;
  }
  for (const auto& t : reader.tensors()) {
    if (used.count(t.name) == 0) report.ignored.push_back(t.name);
  }
  return result;
}

}  // namespace

CheckpointLoadReport LoadCheckpointInto(torch::nn::Module& network, const std::string& configured_prefix,
                                        const std::string& path) {
  const CheckpointLoadReport report = LoadMatching(network, configured_prefix, path, nullptr).report;
  if (!report.ignored.empty()) {
    std::ostringstream names;
    for (size_t i = 0; i < report.ignored.size() && i < 5; ++i) names << (i ? ", " : "") << report.ignored[i];
    RRR_LOG(kWarning) << path << ": ignoring " << report.ignored.size() << " tensor(s) the network does not use ("
                      << names.str() << (report.ignored.size() > 5 ? ", ..." : "") << ")";
  }
  RRR_LOG(kDebug) << path << ": loaded " << report.loaded << " parameters, prefix '" << report.prefix << "'";
  return report;
}

CheckpointLoadReport LoadCheckpoint(Da3Network& network, const std::string& path) {
  return LoadCheckpointInto(*network, network->config().weights_prefix, path);
}

InitializationReport LoadInitialization(Da3Network& network, const std::string& path) {
  LoadResult result = LoadMatching(*network, network->config().weights_prefix, path, IsFamilySpecific);
  InitializationReport report;
  report.path = path;
  report.prefix = result.report.prefix;
  report.loaded = std::move(result.loaded);
  report.initialized = std::move(result.skipped);
  report.unused = std::move(result.report.ignored);
  report.aliased = std::move(result.report.aliased);
  return report;
}

ModelConfig ResolveCheckpointModelConfig(const std::string& checkpoint, const std::string& model_config,
                                         const std::string& fallback_yaml, const std::string& fallback_name) {
  if (!model_config.empty()) return LoadModelConfig(model_config);
  const SafetensorsReader file(checkpoint);
  const auto stored = file.metadata().find("rrr_model_config");
  if (stored != file.metadata().end())
    return ParseModelConfig(stored->second, checkpoint + " (metadata rrr_model_config)");
  return ParseModelConfig(fallback_yaml, fallback_name);
}

ModelConfig ResolveCheckpointModelConfig(const std::string& checkpoint, const std::string& model_config) {
  // R^3-Large: DA3-Large's backbone and head (the config defaults) with the relative decoder.
  return ResolveCheckpointModelConfig(checkpoint, model_config,
                                      "family: r3\ncamera:\n  decoder: relative\nweights_prefix: \"da3.\"\n",
                                      "the R^3-Large default config");
}

bool CheckpointInputSize(const std::string& checkpoint, int* width, int* height) {
  const SafetensorsReader file(checkpoint);
  const auto it = file.metadata().find("rrr_input_size");
  if (it == file.metadata().end()) return false;
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(it->second.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w <= 0 || h <= 0 ||
      w % 14 != 0 || h % 14 != 0) {
    throw InputError(checkpoint, "metadata rrr_input_size", "'" + it->second + "' is not a valid size",
                     "WxH with both sides multiples of 14");
  }
  *width = w;
  *height = h;
  return true;
}

}  // namespace rrr
