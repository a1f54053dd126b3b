// rrr/core/split_mix64: SplitMix64 (Steele, Lea, Flood 2014), a tiny, well-mixed, seedable generator
// whose numbers are the same on every platform and standard library (the std:: distributions are
// implementation-defined). Used where a run must be reproducible bit for bit from a seed.
#pragma once

#include <cstdint>

#include "rrr/core/error.h"

namespace rrr {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, bound) without modulo bias (rejection of the incomplete top range).
  uint64_t Below(uint64_t bound) {
    RRR_CHECK(bound > 0) << "empty range";
    const uint64_t limit = UINT64_MAX - UINT64_MAX % bound;
    uint64_t value;
    do {
      value = Next();
    } while (value >= limit);
    return value % bound;
  }
  // Uniform in [0, 1) from the top 53 bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

 private:
  uint64_t state_;
};

}  // namespace rrr
