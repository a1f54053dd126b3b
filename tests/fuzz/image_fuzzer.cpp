// tests/fuzz/image_fuzzer: images through the project's loader (rrr/io/image_io.h: OpenCV's
// decoders behind rrr's checks of depth and channels) as the dataset readers call it: 8-bit colour,
// 8-bit grey, 16-bit depth PNG. Every decoded pixel is read. OpenCV itself is not instrumented,
// so this target finds crashes and uncaught exceptions of the decoders and rrr's wrapper, not
// silent over-reads inside OpenCV.
#include "rrr/core/error.h"
#include "rrr/io/image_io.h"
#include "tests/fuzz/fuzz_target.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = rrr::fuzz::WriteScratch("image", rrr::fuzz::Bytes(data, size));
  try {
    const rrr::Image8 rgb = rrr::ReadImageRgb8(path);
    if (rgb.pixels.size() != static_cast<std::size_t>(rgb.width) * rgb.height * 3) __builtin_trap();
    for (uint8_t v : rgb.pixels) rrr::fuzz::Touch(v);
  } catch (const rrr::InputError&) {
  }
  try {
    const rrr::Image8 gray = rrr::ReadImageGray8(path);
    for (uint8_t v : gray.pixels) rrr::fuzz::Touch(v);
  } catch (const rrr::InputError&) {
  }
  try {
    const rrr::Image16 depth = rrr::ReadImage16(path);
    if (depth.pixels.size() != static_cast<std::size_t>(depth.width) * depth.height) __builtin_trap();
    for (uint16_t v : depth.pixels) rrr::fuzz::Touch(v);
  } catch (const rrr::InputError&) {
  }
  return 0;
}
