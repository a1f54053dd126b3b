// tests/fuzz/safetensors_fuzzer: libFuzzer target for the safetensors reader.
//
// Every input must either parse into a reader whose tensors can all be read back, or raise an
// InputError; anything else (a crash, an over-read caught by AddressSanitizer, another
// exception type) is a bug. Build with clang and -DRRR_BUILD_FUZZERS=ON, then run e.g.
//   build-fuzz/tests/fuzz/safetensors_fuzzer -max_total_time=300 tests/fuzz/corpus
#include <cstddef>
#include <cstdint>
#include <string>

#include "rrr/core/error.h"
#include "rrr/io/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const rrr::SafetensorsReader reader =
        rrr::SafetensorsReader::FromBytes(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    volatile float sink = 0;
    for (const auto& t : reader.tensors()) {
      const uint8_t* bytes = reader.Data(t);
      for (uint64_t i = t.begin; i < t.end; ++i) sink = sink + bytes[i - t.begin];  // touch every byte
      if (t.dtype == "F32" || t.dtype == "F16" || t.dtype == "BF16" || t.dtype == "F64") {
        for (float v : reader.ReadFloat32(t.name)) sink = sink + v;
      }
    }
    for (const auto& [key, value] : reader.metadata()) sink = sink + static_cast<float>(key.size() + value.size());
  } catch (const rrr::InputError&) {
  }
  return 0;
}
