// rrr/reconstruct/reconstruction_mode: how a run uses the network, as an enum (named only at the
// options boundary). Its own header, free of LibTorch, for the options structs that carry it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rrr {

// mode: stream, full.
enum class ReconstructionMode {
  kStream,  // causal, one frame at a time against the KV cache, the streaming back-end: bounded memory
  kFull,    // the whole clip in one bidirectional forward, every ordered pair, pose-graph refinement
};

// The names, in enumerator order.
inline const std::vector<std::string>& ReconstructionModeNames() {
  static const std::vector<std::string> names = {"stream", "full"};
  return names;
}
inline const std::string& ReconstructionModeName(ReconstructionMode mode) {
  return ReconstructionModeNames().at(static_cast<std::size_t>(mode));
}

}  // namespace rrr
