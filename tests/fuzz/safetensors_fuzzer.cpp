// tests/fuzz/safetensors_fuzzer: the safetensors reader (rrr/io/safetensors.h). Every input must
// parse into a reader whose tensors can all be read back, or raise an InputError.
#include "rrr/core/error.h"
#include "rrr/io/safetensors.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const rrr::SafetensorsReader reader = rrr::SafetensorsReader::FromBytes(rrr::fuzz::Bytes(data, size), "fuzz");
    for (const auto& t : reader.tensors()) {
      const uint8_t* bytes = reader.Data(t);
      for (uint64_t i = t.begin; i < t.end; ++i) rrr::fuzz::Touch(bytes[i - t.begin]);  // touch every byte
      if (t.dtype == "F32" || t.dtype == "F16" || t.dtype == "BF16" || t.dtype == "F64") {
        for (float v : reader.ReadFloat32(t.name)) rrr::fuzz::Touch(v);
      }
    }
    for (const auto& [key, value] : reader.metadata()) rrr::fuzz::Touch(static_cast<double>(key.size() + value.size()));
  } catch (const rrr::InputError&) {
  }
  return 0;
}
