// tests/model/forward_cli_test: `rrr forward` as a user runs it, on both parity cases; every key
// of the reference run is compared at the strict tolerance. Also its error exits.
#include <gtest/gtest.h>
#include <unistd.h>
#include <torch/torch.h>

#include <filesystem>

#include "tests/cli/run_command.h"
#include "tests/model/parity_util.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using testing::ExpectStrictClose;
using testing::ParityCase;
using testing::RunRrr;

std::string Args(const std::string& c, const std::string& out, const std::string& extra) {
  return "forward --model-config '" + ParityCase(c + "/model.json") + "' --weights '" +
         ParityCase(c + "/weights.safetensors") + "' --inputs '" + ParityCase(c + "/inputs.safetensors") + "' --out '" +
         out + "' " + extra;
}

std::string TempOut(const std::string& name) {
  return (fs::temp_directory_path() / ("rrr_fwd_cli_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(ForwardCli, R3CausalMatchesEveryReferenceKey) {
  const std::string out = TempOut("r3.safetensors");
  const auto result = RunRrr(Args("r3_tiny_a", out, "--attention causal"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const SafetensorsReader ours(out), ref(ParityCase("r3_tiny_a/outputs.safetensors"));
  int compared = 0;
  for (const auto& info : ref.tensors()) {
    if (info.name.compare(0, 5, "full.") == 0) continue;
    ASSERT_NE(ours.Find(info.name), nullptr) << info.name;
    ExpectStrictClose(LoadTensorF32(ours, info.name), LoadTensorF32(ref, info.name), info.name);
    ++compared;
  }
  EXPECT_EQ(compared, 15);
  EXPECT_EQ(ours.metadata().at("attention"), "causal");
  fs::remove(out);
}

TEST(ForwardCli, Da3FullMatchesEveryReferenceKey) {
  const std::string out = TempOut("da3.safetensors");
  const auto result = RunRrr(Args("da3_tiny_a", out, "--attention full --condition"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const SafetensorsReader ours(out), ref(ParityCase("da3_tiny_a/outputs.safetensors"));
  for (const auto& info : ref.tensors()) {
    ASSERT_NE(ours.Find(info.name), nullptr) << info.name;
    ExpectStrictClose(LoadTensorF32(ours, info.name), LoadTensorF32(ref, info.name), info.name);
  }
  EXPECT_EQ(ours.tensors().size(), ref.tensors().size());
  fs::remove(out);
}

TEST(ForwardCli, BadInputsGiveClearErrors) {
  const std::string out = TempOut("bad.safetensors");
  // R^3 weights under a DA3 config: every missing key is named.
  auto r = RunRrr("forward --model-config '" + ParityCase("da3_tiny_a/model.json") + "' --weights '" +
                  ParityCase("r3_tiny_a/weights.safetensors") + "' --inputs '" +
                  ParityCase("da3_tiny_a/inputs.safetensors") + "' --out '" + out + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cam_enc.trunk_norm.weight"), std::string::npos) << r.err;
  // A weights file that is not safetensors.
  r = RunRrr(Args("da3_tiny_a", out, "")
                 .replace(Args("da3_tiny_a", out, "").find(ParityCase("da3_tiny_a/weights.safetensors")),
                          ParityCase("da3_tiny_a/weights.safetensors").size(), ParityCase("da3_tiny_a/README.md")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("README.md"), std::string::npos) << r.err;
  // --condition on an R^3 model.
  r = RunRrr(Args("r3_tiny_a", out, "--condition"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--condition"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  r = RunRrr(Args("r3_tiny_a", out, "--device tpu"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cpu, cuda or cuda:N"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace rrr
