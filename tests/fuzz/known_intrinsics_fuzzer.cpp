// tests/fuzz/known_intrinsics_fuzzer: `--intrinsics` (rrr/io/known_intrinsics.h) on the same bytes as
// an argument string, a matrix text file, a COLMAP cameras.txt and a cameras.bin. A parsed camera
// must pass its own check (finite, positive focal lengths).
#include <cmath>

#include "rrr/core/error.h"
#include "rrr/io/known_intrinsics.h"
#include "tests/fuzz/fuzz_target.h"
#include "tests/fuzz/scratch_file.h"

namespace {

void Parse(const std::string& argument) {
  try {
    const rrr::KnownIntrinsics k = rrr::ParseKnownIntrinsics(argument);
    if (!(k.intrinsics.fx > 0 && k.intrinsics.fy > 0 && std::isfinite(k.intrinsics.cx) &&
          std::isfinite(k.intrinsics.cy))) {
      __builtin_trap();
    }
  } catch (const rrr::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = rrr::fuzz::Bytes(data, size);
  if (bytes.find('\0') == std::string::npos && bytes.find('/') == std::string::npos) Parse(bytes);
  Parse(rrr::fuzz::WriteScratch("K.txt", bytes));
  Parse(rrr::fuzz::WriteScratch("cameras.txt", bytes));
  Parse(rrr::fuzz::WriteScratch("cameras.bin", bytes));
  return 0;
}
