#include "rrr/stream/context_policy.h"

#include <algorithm>

namespace rrr {

std::vector<int64_t> ApplyContextPolicy(const ContextOptions& options, const std::vector<int64_t>& cache,
                                        const std::vector<int64_t>& anchors, const std::vector<int64_t>& bank,
                                        const std::vector<int64_t>& recent_accepted) {
  if (options.mode == ContextMode::kAll) return cache;
  auto contains = [](const std::vector<int64_t>& v, int64_t x) { return std::find(v.begin(), v.end(), x) != v.end(); };
  const std::size_t n = std::min<std::size_t>(recent_accepted.size(), options.recent_frames);
  const std::vector<int64_t> recent(recent_accepted.end() - n, recent_accepted.end());
  std::vector<int64_t> kept;
  for (int64_t f : cache) {
    if (contains(anchors, f) || contains(bank, f) || contains(recent, f)) kept.push_back(f);
  }
  return kept;
}

}  // namespace rrr
