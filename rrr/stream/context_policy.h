// rrr/stream/context_policy: which frames stay in the network's KV cache after a step.
//
// The cache holds the active context C_t, i.e. the references of the next frame. Mode "all"
// keeps every accepted frame of the segment (official kv_cache_mode all). Mode "keyframes" keeps
// the segment anchors, the keyframe bank and the last `recent_frames` accepted frames: the paper's
// {1} U B_t with recent_frames 0, the official dynamic mode with recent_frames 1. Order is cache
// order (the order frames entered the cache), which is also the aggregation's candidate order.
#pragma once

#include <cstdint>
#include <vector>

#include "rrr/stream/stream_options.h"

namespace rrr {

// `cache`: the cache including the frame just appended; returns the kept frames in cache order.
std::vector<int64_t> ApplyContextPolicy(const ContextOptions& options, const std::vector<int64_t>& cache,
                                        const std::vector<int64_t>& anchors, const std::vector<int64_t>& bank,
                                        const std::vector<int64_t>& recent_accepted);

}  // namespace rrr
