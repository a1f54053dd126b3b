// tests/model/parity_util: the strict parity criterion of data/parity/README.md and fixture paths.
#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>

#include "rrr/io/safetensors.h"
#include "rrr/model/tensor_io.h"

namespace rrr::testing {

inline std::string ParityCase(const std::string& rel) { return std::string(RRR_TEST_DATA_DIR) + "/parity/" + rel; }

// The device the network parity suites run on: RRR_TEST_DEVICE (cpu, cuda, cuda:N; cpu when unset).
// scripts/gpu_check.sh runs them with cuda.
inline std::string TestDevice() {
  const char* device = std::getenv("RRR_TEST_DEVICE");
  return device != nullptr && *device != '\0' ? device : "cpu";
}

// The checks every comparison starts with: `ours` is defined, has ref's shape and is finite.
// Returns both in float64 on the CPU, or nothing when a comparison cannot go on.
inline std::optional<std::pair<torch::Tensor, torch::Tensor>> ComparableTensors(const torch::Tensor& ours_in,
                                                                                const torch::Tensor& ref_in,
                                                                                const std::string& what) {
  EXPECT_TRUE(ours_in.defined()) << what << " is missing";
  if (!ours_in.defined()) return std::nullopt;
  torch::Tensor ours = ours_in.detach().to(torch::kFloat64).cpu();
  torch::Tensor ref = ref_in.detach().to(torch::kFloat64).cpu();
  EXPECT_EQ(ours.sizes(), ref.sizes()) << what;
  if (ours.sizes() != ref.sizes()) return std::nullopt;
  EXPECT_TRUE(torch::isfinite(ours).all().item<bool>()) << what << " has non-finite values";
  return std::make_pair(std::move(ours), std::move(ref));
}

// |ours - ref| <= 2e-5 + 2e-5 |ref| for every element; returns the max abs difference.
inline double ExpectStrictClose(const torch::Tensor& ours_in, const torch::Tensor& ref_in, const std::string& what) {
  const auto tensors = ComparableTensors(ours_in, ref_in, what);
  if (!tensors) return 0;
  const auto& [ours, ref] = *tensors;
  const torch::Tensor diff = (ours - ref).abs();
  const torch::Tensor excess = diff - (2e-5 + 2e-5 * ref.abs());
  const double max_diff = ours.numel() ? diff.max().item<double>() : 0.0;
  const int64_t bad = (excess > 0).sum().item<int64_t>();
  EXPECT_EQ(bad, 0) << what << ": " << bad << " of " << ours.numel()
                    << " elements outside the strict tolerance, max |d| = " << max_diff;
  return max_diff;
}

// bf16 autocast (products in bf16 with fp32 accumulation, norms in fp32) cannot meet the strict
// criterion. Its stated criterion, per tensor: max |ours - ref| <= kBf16Tolerance * max |ref|.
// Measured on the CPU (LibTorch 1.13): at most 0.060, on the exp-activated depth of da3_tiny_a.
// Returns the ratio.
constexpr double kBf16Tolerance = 0.1;
inline double ExpectBf16Close(const torch::Tensor& ours_in, const torch::Tensor& ref_in, const std::string& what) {
  const auto tensors = ComparableTensors(ours_in, ref_in, what);
  if (!tensors || tensors->first.numel() == 0) return 0;
  const auto& [ours, ref] = *tensors;
  const double ratio = (ours - ref).abs().max().item<double>() / std::max(ref.abs().max().item<double>(), 1e-12);
  EXPECT_LE(ratio, kBf16Tolerance) << what << ": max |d| / max |ref| = " << ratio;
  return ratio;
}

}  // namespace rrr::testing
