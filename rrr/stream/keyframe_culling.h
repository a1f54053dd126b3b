// rrr/stream/keyframe_culling: which keyframe leaves a full bank.
//
// Paper: the lowest utility u_j = d_j * c_j, d_j = min over other entries of (1 - cos(tok_i, tok_j))
// (distinctiveness), c_j = max over other entries of the averaged pair confidence between i and j
// (recorded when the later of the two was paired with the earlier). Official: the lowest frame
// score (running max of its outgoing edge scores), no distinctiveness. Ties go to the oldest frame;
// a protected anchor is never chosen.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rrr/stream/stream_options.h"

namespace rrr {

struct BankEntry {
  int64_t frame = -1;
  std::vector<double> summary;  // L2-normalised token
  double score = 0.0;           // official frame score (running max)
  bool is_anchor = false;
  // Averaged pair confidence to other bank entries, (frame, c_bar); entries of culled frames are pruned.
  std::vector<std::pair<int64_t, double>> pair_confidence;
};

// Utility u_j of every entry (same order). An entry without another entry has d_j = 1, and an entry
// without a recorded pair to the rest has c_j = 0.
std::vector<double> KeyframeUtilities(const std::vector<BankEntry>& entries);

// Index of the entry to cull by the lowest utility or the lowest score; -1 when nothing may be culled.
int SelectCullVictim(const std::vector<BankEntry>& entries, KeyframeCulling culling, bool protect_anchor);

}  // namespace rrr
