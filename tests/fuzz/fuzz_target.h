// tests/fuzz/fuzz_target: what every fuzz target of tests/fuzz shares. A target defines
// LLVMFuzzerTestOneInput, which feeds one input to the parser under test and accepts two outcomes:
// a parsed value (then touched in full, so over-reads show) or rrr::InputError. Anything else -- a
// crash, a sanitizer report, another exception type, a hang -- is a finding.
//
// The same source is built twice: with clang, libFuzzer and ASan / UBSan as a fuzzer
// (-DRRR_BUILD_FUZZERS=ON, scripts/fuzz.sh), and with the normal toolchain as a corpus replay run
// by ctest (tests/fuzz/replay_main.cpp), so every committed input is checked on every build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace rrr::fuzz {

inline std::string Bytes(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Keeps the compiler from dropping reads whose results are otherwise unused.
inline void Touch(double value) {
  static volatile double sink = 0.0;
  sink = sink + value;
}

}  // namespace rrr::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
