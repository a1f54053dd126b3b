// tests/model/network_parity_test: the whole network against the official code's outputs on the
// parity fixtures (tests/data/parity, copied from data/parity), at the strict tolerance, for
// every stored tensor: da3_tiny_a full, pose-conditioned, causal, prefix1 and prefix2;
// r3_tiny_a causal and full with every ordered pair. Runs through RunForwardExport, the library
// function behind `rrr forward`, so the written key names are checked too. The network runs on
// RRR_TEST_DEVICE (tests/model/parity_util.h); the bf16 cases check autocast at its stated tolerance.
#include <gtest/gtest.h>
#include <unistd.h>
#include <torch/torch.h>

#include <filesystem>
#include <thread>

#include "rrr/core/options.h"
#include "rrr/model/forward_export.h"
#include "tests/model/parity_util.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using testing::ExpectBf16Close;
using testing::ExpectStrictClose;
using testing::ParityCase;
using testing::TestDevice;

class NetworkParity : public ::testing::Test {
 protected:
  void SetUp() override {
    at::set_num_threads(std::max(1u, std::thread::hardware_concurrency()));
    out_ =
        (fs::temp_directory_path() / ("rrr_parity_" + std::to_string(::getpid()) + "_" +
                                      ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".safetensors"))
            .string();
  }
  void TearDown() override { fs::remove(out_); }

  // Runs the export and compares every reference key starting with `ref_prefix` (minus the
  // prefix; keys with another '/' or '.'-prefix group are skipped) against our output.
  void RunAndCompare(const std::string& case_name, const std::string& reference, const std::string& attention,
                     bool condition, int frames, const std::string& ref_prefix, size_t expected_keys,
                     const std::string& precision = "fp32") {
    ForwardExportOptions o;
    o.model_config = ParityCase(case_name + "/model.json");
    o.weights = ParityCase(case_name + "/weights.safetensors");
    o.inputs = ParityCase(case_name + "/inputs.safetensors");
    o.out = out_;
    o.attention = EnumFromName<GlobalAttentionMode>("test", "attention", attention, GlobalAttentionModeNames());
    o.condition = condition;
    o.frames = frames;
    o.device = TestDevice();
    o.precision = EnumFromName<NetworkPrecision>("test", "precision", precision, NetworkPrecisionNames());
    RunForwardExport(o);
    const SafetensorsReader ours(out_);
    const SafetensorsReader ref(ParityCase(case_name + "/" + reference));
    size_t compared = 0;
    for (const auto& info : ref.tensors()) {
      std::string key = info.name;
      if (key.compare(0, ref_prefix.size(), ref_prefix) != 0) continue;
      key = key.substr(ref_prefix.size());
      // Skip the other runs stored in the same file (prefix1/, prefix2/, full., posecond/ ...).
      if (ref_prefix.empty() && (key.find('/') != std::string::npos || key.compare(0, 5, "full.") == 0)) {
        if (!(condition && key.compare(0, 9, "posecond/") == 0)) continue;
      }
      ASSERT_NE(ours.Find(key), nullptr) << "our output lacks " << key;
      const std::string what = case_name + " " + attention + " " + precision + " " + info.name;
      const double d = precision == "bf16"
                           ? ExpectBf16Close(LoadTensorF32(ours, key), LoadTensorF32(ref, info.name), what)
                           : ExpectStrictClose(LoadTensorF32(ours, key), LoadTensorF32(ref, info.name), what);
      RecordProperty(info.name, std::to_string(d));
      ++compared;
    }
    EXPECT_EQ(compared, expected_keys);
  }

  std::string out_;
};

TEST_F(NetworkParity, Da3FullAndPoseConditioned) {
  // 14 unconditioned keys + 9 posecond/ keys.
  RunAndCompare("da3_tiny_a", "outputs.safetensors", "full", /*condition=*/true, 0, "", 23);
}

TEST_F(NetworkParity, Da3Causal) {
  RunAndCompare("da3_tiny_a", "outputs_causal.safetensors", "causal", false, 0, "", 14);
}

TEST_F(NetworkParity, Da3CausalPrefix1) {
  RunAndCompare("da3_tiny_a", "outputs_causal.safetensors", "causal", false, 1, "prefix1/", 14);
}

TEST_F(NetworkParity, Da3CausalPrefix2) {
  RunAndCompare("da3_tiny_a", "outputs_causal.safetensors", "causal", false, 2, "prefix2/", 14);
}

TEST_F(NetworkParity, R3CausalAllOrderedPairs) {
  RunAndCompare("r3_tiny_a", "outputs.safetensors", "causal", false, 0, "", 15);
}

TEST_F(NetworkParity, R3FullAllOrderedPairs) {
  RunAndCompare("r3_tiny_a", "outputs.safetensors", "full", false, 0, "full.", 15);
}

TEST_F(NetworkParity, Da3FullUnderBf16AutocastWithinItsTolerance) {
  RunAndCompare("da3_tiny_a", "outputs.safetensors", "full", /*condition=*/true, 0, "", 23, "bf16");
}

TEST_F(NetworkParity, R3CausalUnderBf16AutocastWithinItsTolerance) {
  RunAndCompare("r3_tiny_a", "outputs.safetensors", "causal", false, 0, "", 15, "bf16");
}

}  // namespace
}  // namespace rrr
