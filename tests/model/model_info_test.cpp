// tests/model/model_info_test: configs/model/*.yaml build the networks of the official code --
// DA3-Large's 643 state-dict names and shapes exactly (data/parity/da3_large_keys.tsv) and
// 410,941,767 parameters, R^3-large's 372,623,698, DA3-Small's 34,299,463, DA3-Metric-Large's
// (data/parity/da3_metric_large_keys.tsv) 334,171,394 -- and `rrr
// model-info` reports them. Networks are built on the meta device: no memory, no time.
#include <gtest/gtest.h>
#include <unistd.h>
#include <torch/torch.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "rrr/io/safetensors.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/mono_depth_network.h"
#include "rrr/model/model_config.h"
#include "rrr/model/parameter_summary.h"
#include "tests/cli/run_command.h"

namespace rrr {
namespace {

std::string ConfigPath(const std::string& name) {
  return std::string(RRR_TEST_DATA_DIR) + "/../../configs/model/" + name;
}

std::string ShapeString(c10::IntArrayRef sizes) {
  std::string s = "[";
  for (size_t i = 0; i < sizes.size(); ++i) s += (i ? "," : "") + std::to_string(sizes[i]);
  return s + "]";
}

// name -> shape of every state-dict entry of a network built from `config_path`.
std::map<std::string, std::string> NetworkKeys(const std::string& config_path, ParameterSummary* summary) {
  const Da3Network net(LoadModelConfig(config_path), torch::TensorOptions().device(torch::kMeta));
  std::map<std::string, std::string> keys;
  for (const auto& item : net->named_parameters(true)) keys[item.key()] = ShapeString(item.value().sizes());
  if (summary != nullptr) *summary = SummarizeParameters(*net, 2);
  return keys;
}

// A key list of tests/data/parity: key <TAB> shape <TAB> dtype <TAB> storage, keys prefixed "model.".
std::map<std::string, std::string> KeysTsv(const std::string& name) {
  std::ifstream in(std::string(RRR_TEST_DATA_DIR) + "/parity/" + name);
  EXPECT_TRUE(in.good());
  std::map<std::string, std::string> keys;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string key, shape;
    std::getline(fields, key, '\t');
    std::getline(fields, shape, '\t');
    EXPECT_EQ(key.rfind("model.", 0), 0u) << key;
    keys[key.substr(6)] = shape;
  }
  return keys;
}

std::map<std::string, std::string> Da3LargeKeysTsv() { return KeysTsv("da3_large_keys.tsv"); }

TEST(ModelConfigs, Da3LargeHasExactlyTheOfficialStateDict) {
  ParameterSummary summary;
  const auto ours = NetworkKeys(ConfigPath("da3_large.yaml"), &summary);
  const auto official = Da3LargeKeysTsv();
  ASSERT_EQ(official.size(), 643u);
  for (const auto& [key, shape] : official) {
    auto it = ours.find(key);
    if (it == ours.end()) {
      ADD_FAILURE() << "missing " << key;
    } else {
      EXPECT_EQ(it->second, shape) << key;
    }
  }
  for (const auto& [key, shape] : ours) EXPECT_TRUE(official.count(key)) << "extra " << key;
  EXPECT_EQ(summary.total_params, 410941767);
  EXPECT_EQ(summary.state_dict_entries, 643);
  EXPECT_EQ(summary.unique_tensors, 637);  // the tied aux LayerNorm counts once
}

// configs/model/da3_metric_large.yaml against the key list the official code builds for
// da3metric-large.yaml (406 entries, none tied, 334,171,394 parameters).
TEST(ModelConfigs, Da3MetricLargeHasExactlyTheOfficialStateDict) {
  const MonoDepthNetwork net(LoadModelConfig(ConfigPath("da3_metric_large.yaml")),
                             torch::TensorOptions().device(torch::kMeta));
  std::map<std::string, std::string> ours;
  for (const auto& item : net->named_parameters(true)) ours[item.key()] = ShapeString(item.value().sizes());
  const auto official = KeysTsv("da3_metric_large_keys.tsv");
  ASSERT_EQ(official.size(), 406u);
  EXPECT_EQ(ours, official);
  const ParameterSummary summary = SummarizeParameters(*net, 1);
  EXPECT_EQ(summary.total_params, 334171394);
  // The default architecture of a checkpoint without rrr metadata is the same network.
  const ModelConfig fallback =
      ResolveMonoModelConfig(std::string(RRR_TEST_DATA_DIR) + "/parity/da3_metric_tiny_a/weights.safetensors", "");
  const MonoDepthNetwork again(fallback, torch::TensorOptions().device(torch::kMeta));
  EXPECT_EQ(SummarizeParameters(*again, 1).total_params, 334171394);
}

TEST(ModelConfigs, R3LargeIsDa3LargeWithoutEncoderPlusThePairHead) {
  ParameterSummary summary;
  const auto ours = NetworkKeys(ConfigPath("r3_large.yaml"), &summary);
  EXPECT_EQ(summary.total_params, 372623698);
  EXPECT_EQ(summary.state_dict_entries, 593);
  EXPECT_EQ(summary.unique_tensors, 587);  // 593 names, the 6 tied aux-LN copies counted once
  std::map<std::string, std::string> expected;
  for (const auto& [key, shape] : Da3LargeKeysTsv()) {
    if (key.rfind("cam_enc.", 0) != 0) expected[key] = shape;
  }
  // docs/r3_official.md a.6: the keys R^3 adds.
  const std::map<std::string, std::string> added = {
      {"cam_dec.rel_backbone.0.weight", "[2048,4096]"}, {"cam_dec.rel_backbone.0.bias", "[2048]"},
      {"cam_dec.rel_backbone.2.weight", "[2048,2048]"}, {"cam_dec.rel_backbone.2.bias", "[2048]"},
      {"cam_dec.fc_rel_t.weight", "[3,2048]"},          {"cam_dec.fc_rel_t.bias", "[3]"},
      {"cam_dec.fc_rel_qvec.weight", "[4,2048]"},       {"cam_dec.fc_rel_qvec.bias", "[4]"},
      {"cam_dec.fc_rel_conf.weight", "[1,2048]"},       {"cam_dec.fc_rel_conf.bias", "[1]"},
      {"cam_dec.fc_rel_conf_t.weight", "[1,2048]"},     {"cam_dec.fc_rel_conf_t.bias", "[1]"},
      {"cam_dec.fc_abs_fov.0.weight", "[2,2048]"},      {"cam_dec.fc_abs_fov.0.bias", "[2]"}};
  expected.insert(added.begin(), added.end());
  EXPECT_EQ(ours, expected);
  // Per-module counts of docs/r3_official.md a.5.
  std::map<std::string, int64_t> groups;
  for (const ParameterGroup& g : summary.groups) groups[g.name] = g.params;
  EXPECT_EQ(groups["backbone"], 304373760);
  EXPECT_EQ(groups["head"], 47229246);
  EXPECT_EQ(groups["cam_dec"], 21020692);
  EXPECT_EQ(groups["cam_dec.rel_backbone"], 12587008);
}

TEST(ModelConfigs, SmallConfigsBuild) {
  ParameterSummary da3_small, r3_small;
  NetworkKeys(ConfigPath("da3_small.yaml"), &da3_small);
  EXPECT_EQ(da3_small.total_params, 34299463);  // docs/da3_architecture.md section 4
  const auto r3_keys = NetworkKeys(ConfigPath("r3_small.yaml"), &r3_small);
  // r3_small: DA3-Small's backbone (qk-norm from 6 instead of 4: 2 blocks x 4 x 64 fewer) and head,
  // no encoder, and the relative decoder on 768-wide tokens.
  const int64_t c = 768;
  const int64_t abs_dec = 2 * (c * c + c) + (3 + 4 + 2) * (c + 1);
  const int64_t rel = (2 * c * c + c) + (c * c + c) + (3 + 4 + 1 + 1 + 2) * (c + 1);
  std::map<std::string, int64_t> da3_groups, r3_groups;
  for (const ParameterGroup& g : da3_small.groups) da3_groups[g.name] = g.params;
  for (const ParameterGroup& g : r3_small.groups) r3_groups[g.name] = g.params;
  EXPECT_EQ(r3_groups["backbone"], da3_groups["backbone"] - 2 * 4 * 64);
  EXPECT_EQ(r3_groups["head"], da3_groups["head"]);
  EXPECT_EQ(da3_groups["cam_dec"], abs_dec);
  EXPECT_EQ(r3_groups["cam_dec"], abs_dec + rel);
  EXPECT_EQ(r3_keys.count("cam_enc.token_norm.weight"), 0u);
}

TEST(ModelConfigs, ParityCasesBuildTheNamesOfTheirWeightFiles) {
  for (const std::string c : {"da3_tiny_a", "r3_tiny_a"}) {
    const std::string dir = std::string(RRR_TEST_DATA_DIR) + "/parity/" + c;
    const auto ours = NetworkKeys(dir + "/model.json", nullptr);
    const SafetensorsReader weights(dir + "/weights.safetensors");
    const std::string prefix = LoadModelConfig(dir + "/model.json").weights_prefix;
    std::map<std::string, std::string> stored;
    for (const SafetensorsTensorInfo& t : weights.tensors()) {
      stored[t.name.substr(prefix.size())] = ShapeString(t.shape);
    }
    for (const auto& [key, shape] : stored) {
      auto it = ours.find(key);
      ASSERT_NE(it, ours.end()) << c << ": " << key;
      EXPECT_EQ(it->second, shape) << c << ": " << key;
    }
    // Every name of ours is stored, except the tied aux LayerNorm copies the DA3 file stores once.
    for (const auto& [key, shape] : ours) {
      if (!stored.count(key)) {
        EXPECT_NE(key.find("output_conv2_aux."), std::string::npos) << c << ": " << key;
      }
    }
  }
}

TEST(ModelInfoCli, JsonReportsTheTotal) {
  const auto result = testing::RunRrr("model-info --json --model-config '" + ConfigPath("r3_large.yaml") + "'");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json j = nlohmann::json::parse(result.out);
  EXPECT_EQ(j.at("total_params").get<int64_t>(), 372623698);
  EXPECT_EQ(j.at("family").get<std::string>(), "r3");
  bool has_head = false;
  for (const auto& m : j.at("modules")) has_head |= m.at("name") == "head" && m.at("params") == 47229246;
  EXPECT_TRUE(has_head) << result.out;
}

TEST(ModelInfoCli, TableAndErrors) {
  const auto table = testing::RunRrr("model-info --model-config '" + ConfigPath("da3_large.yaml") + "'");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("410,941,767"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("cam_enc"), std::string::npos) << table.out;
  // A config with a wrong key names the file and the key.
  const std::string bad =
      (std::filesystem::temp_directory_path() / ("rrr_model_info_bad_" + std::to_string(::getpid()) + ".yaml"))
          .string();
  std::ofstream(bad) << "family: r3\nhead:\n  featurez: 64\n";
  const auto err = testing::RunRrr("model-info --model-config '" + bad + "'");
  EXPECT_NE(err.exit_code, 0);
  EXPECT_NE(err.err.find("featurez"), std::string::npos) << err.err;
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace rrr
