// tests/fuzz/ppm_stream_fuzzer: `rrr reconstruct --input -`'s reader (rrr/reconstruct/frame_source.h,
// OpenPpmStream): the input is the bytes arriving on standard input, read through fmemopen. Every
// frame is preprocessed at a small size (long edge 28) and its pixels touched; the end of the input
// or an InputError ends the stream.
#include <cstdio>

#include "rrr/core/error.h"
#include "rrr/reconstruct/frame_source.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;  // fmemopen refuses an empty buffer
  std::FILE* in = fmemopen(const_cast<uint8_t*>(data), size, "rb");
  if (in == nullptr) return 0;
  rrr::FrameSourceOptions options;
  options.size = 28;
  try {
    auto source = rrr::OpenPpmStream(in, options);
    while (std::optional<rrr::SourceFrame> frame = source->Next()) {
      if (frame->network_input.size() != static_cast<size_t>(3) * frame->width * frame->height) __builtin_trap();
      for (float v : frame->network_input) rrr::fuzz::Touch(v);
    }
  } catch (const rrr::InputError&) {
  }
  std::fclose(in);
  return 0;
}
