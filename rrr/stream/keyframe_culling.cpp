#include "rrr/stream/keyframe_culling.h"

#include <algorithm>
#include <limits>

#include "rrr/core/error.h"

namespace rrr {
namespace {
double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}
}  // namespace

std::vector<double> KeyframeUtilities(const std::vector<BankEntry>& entries) {
  std::vector<double> utility(entries.size());
  for (std::size_t j = 0; j < entries.size(); ++j) {
    double d = 1.0;
    bool any = false;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (i == j) continue;
      const double dist = 1.0 - Dot(entries[i].summary, entries[j].summary);
      d = any ? std::min(d, dist) : dist;
      any = true;
    }
    double c = 0.0;
    for (const auto& [other, conf] : entries[j].pair_confidence) {
      for (const BankEntry& e : entries) {
        if (e.frame == other) c = std::max(c, conf);
      }
    }
    utility[j] = d * c;
  }
  return utility;
}

int SelectCullVictim(const std::vector<BankEntry>& entries, KeyframeCulling culling, bool protect_anchor) {
  const std::vector<double> value = culling == KeyframeCulling::kUtility ? KeyframeUtilities(entries) : [&] {
    std::vector<double> s;
    for (const BankEntry& e : entries) s.push_back(e.score);
    return s;
  }();
  int best = -1;
  for (std::size_t j = 0; j < entries.size(); ++j) {
    if (protect_anchor && entries[j].is_anchor) continue;
    // Strictly lower wins; on ties the older frame (smaller id) wins.
    if (best < 0 || value[j] < value[best] || (value[j] == value[best] && entries[j].frame < entries[best].frame)) {
      best = static_cast<int>(j);
    }
  }
  return best;
}

}  // namespace rrr
