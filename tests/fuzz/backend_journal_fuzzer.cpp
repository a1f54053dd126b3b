// tests/fuzz/backend_journal_fuzzer: the back-end call journal of a resumable reconstruction
// (resume/backend_journal.bin, rrr/stream/backend_journal.h): parsed, then replayed into a fresh
// streaming back-end, as `rrr reconstruct --resume` does, with the options the seed journals were
// recorded with (official-strided, a forced reset every 6 frames: bridge replays and the depth-RANSAC
// fusion are replayed too).
#include "rrr/core/error.h"
#include "rrr/stream/backend_journal.h"
#include "rrr/stream/stream_backend.h"
#include "rrr/stream/stream_options.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rrr::StreamOptions options = rrr::ResolveStreamOptions(
      "official-strided",
      {"segment.max_segment_frames=6", "segment.min_segment_frames=4", "segment.num_bridge_frames=3"});
  try {
    const std::vector<rrr::BackendCall> calls = rrr::ParseBackendJournal(rrr::fuzz::Bytes(data, size), "fuzz.bin");
    rrr::StreamBackend backend(options);
    rrr::ReplayBackendCalls(backend, calls, "fuzz.bin");
    for (int64_t id : backend.Context()) rrr::fuzz::Touch(static_cast<double>(id));
    rrr::fuzz::Touch(backend.scale_factor());
  } catch (const rrr::InputError&) {
  }
  return 0;
}
