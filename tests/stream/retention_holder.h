// tests/stream/retention_holder: a caller of the stream back-end reduced to what it holds -- the
// frames of its KV cache and the frames whose replay inputs it keeps -- changed only by the
// back-end's RetentionDecisions, as the reconstructor does. Tests check that it then holds exactly
// the back-end's context and every frame a bridge replays.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "rrr/stream/stream_backend.h"

namespace rrr {

struct RetentionHolder {
  std::vector<int64_t> cache, inputs;

  // The network ran on `frame`: its KV entries and its inputs are held.
  void Push(int64_t frame) {
    cache.push_back(frame);
    inputs.push_back(frame);
  }
  // An accepted replay: the fresh cache holds the bridge.
  void ReplaceCache(const std::vector<int64_t>& bridge) { cache = bridge; }
  // Every frame a decision names is one the caller holds (the accepted replay's fresh cache aside).
  void Apply(const RetentionDecision& d, bool cache_replaced = false) {
    for (int64_t f : d.evict) {
      const auto it = std::find(cache.begin(), cache.end(), f);
      if (!cache_replaced) {
        EXPECT_NE(it, cache.end()) << "evicts frame " << f << ", which is not in the cache";
      }
      if (it != cache.end()) cache.erase(it);
    }
    for (int64_t f : d.release) {
      const auto it = std::find(inputs.begin(), inputs.end(), f);
      EXPECT_NE(it, inputs.end()) << "releases frame " << f << ", whose inputs are not held";
      if (it != inputs.end()) inputs.erase(it);
    }
  }
  bool HoldsInputsOf(const std::vector<int64_t>& frames) const {
    for (int64_t f : frames) {
      if (std::find(inputs.begin(), inputs.end(), f) == inputs.end()) return false;
    }
    return true;
  }
  // The cache in the back-end's order, compared as a set (a replaced cache keeps the bridge order).
  static std::vector<int64_t> Sorted(std::vector<int64_t> v) {
    std::sort(v.begin(), v.end());
    return v;
  }
};

}  // namespace rrr
