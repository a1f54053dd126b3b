// rrr/model/network_modes: how a forward of the network runs, as enums, with their names (the
// spelling of options and flags). Free of LibTorch, for the options structs that carry them.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rrr {

// The global blocks' attention over frames (full, causal).
enum class GlobalAttentionMode {
  kFull,    // bidirectional: every frame sees every frame
  kCausal,  // frame f sees frames <= f
};
inline const std::vector<std::string>& GlobalAttentionModeNames() {
  static const std::vector<std::string> names = {"full", "causal"};
  return names;
}

// The forward's arithmetic (fp32, bf16).
enum class NetworkPrecision {
  kFp32,  // strict fp32 (TF32 off on GPUs)
  kBf16,  // bf16 autocast on the device's backend: products in bf16, norms and reductions in fp32
};
inline const std::vector<std::string>& NetworkPrecisionNames() {
  static const std::vector<std::string> names = {"fp32", "bf16"};
  return names;
}

}  // namespace rrr
