// tests/fuzz/ply_fuzzer: the PLY reader (rrr/io/ply.h); every point of a parsed cloud is read.
#include "rrr/core/error.h"
#include "rrr/io/ply.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const rrr::PointCloud cloud = rrr::ParsePly(rrr::fuzz::Bytes(data, size), "fuzz.ply");
    for (const auto& p : cloud.points) rrr::fuzz::Touch(p.x() + p.y() + p.z());
    for (const auto& c : cloud.colors) rrr::fuzz::Touch(c[0] + c[1] + c[2]);
    for (float c : cloud.confidence) rrr::fuzz::Touch(c);
  } catch (const rrr::InputError&) {
  }
  return 0;
}
