// tests/fuzz/npy_fuzzer: .npy and .npz parsing (rrr/io/npy.h, npz.h). The input is tried as a .npy
// file and as a .npz archive; every array that parses is converted to float64 in full.
#include "rrr/core/error.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

void TouchArray(const rrr::NpyArray& a) {
  try {
    for (double v : a.ToFloat64()) rrr::fuzz::Touch(v);
  } catch (const rrr::InputError&) {  // a dtype with no float conversion (strings, objects)
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = rrr::fuzz::Bytes(data, size);
  try {
    TouchArray(rrr::ParseNpy(bytes, "fuzz.npy"));
  } catch (const rrr::InputError&) {
  }
  try {
    for (const auto& [key, array] : rrr::ParseNpz(bytes, "fuzz.npz")) TouchArray(array);
  } catch (const rrr::InputError&) {
  }
  return 0;
}
