// rrr/stream/backend_journal: the calls a reconstructor made to its StreamBackend, in order, as
// binary records, so that a resumed run can rebuild the back-end's state exactly (keyframe bank,
// gate statistics, segments, stored poses) by replaying them: the back-end is deterministic and
// torch-free, and replaying thousands of frames takes milliseconds. The network's state (KV cache)
// is saved separately (Reconstructor::SaveState); docs/reliability.md, "Resuming a reconstruction".
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "rrr/stream/pair_edge.h"
#include "rrr/stream/stream_backend.h"

namespace rrr {

struct BackendCall {
  // kCompleteReset is StreamBackend::CompleteReset. Journals written before it was one call hold
  // kind 3 for depth_ransac's replays; they are read as kCompleteReset (the record is the same).
  enum class Kind : uint8_t { kPushFrame = 1, kCompleteReset = 2, kAnchorScale = 4 };
  Kind kind = Kind::kPushFrame;
  int64_t frame = -1;                    // kPushFrame
  std::vector<double> token;             // kPushFrame
  std::vector<PairEdge> edges;           // kPushFrame
  std::vector<BridgeEdge> bridge_edges;  // kCompleteReset
  std::optional<double> depth_scale;     // kCompleteReset
  double anchor_scale = 1.0;             // kAnchorScale
};

// One record: payload length (uint32, little-endian), then the payload.
std::string EncodeBackendCall(const BackendCall& call);

// Appends records to a journal file (created, or cut back to `resume_at` bytes and continued).
class BackendJournalWriter {
 public:
  BackendJournalWriter(std::string path, int64_t resume_at);
  ~BackendJournalWriter();
  BackendJournalWriter(const BackendJournalWriter&) = delete;
  BackendJournalWriter& operator=(const BackendJournalWriter&) = delete;

  void Append(const BackendCall& call);
  // fsync; the bytes written so far (the journal's length at a snapshot).
  int64_t Flush();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

// The first `bytes` bytes of a journal; InputError naming the file and the record for anything
// that is not a complete, well-formed record.
std::vector<BackendCall> ReadBackendJournal(const std::string& path, int64_t bytes);
std::vector<BackendCall> ParseBackendJournal(const std::string& data, const std::string& source);

// Replays the calls into `backend`, which must be fresh and built with the options of the journal's
// run; InputError naming `source` if a call does not fit the replayed state (e.g. a bridge replay
// without a reset), or the back-end's own InputError for a call it refuses.
void ReplayBackendCalls(StreamBackend& backend, const std::vector<BackendCall>& calls,
                        const std::string& source = "back-end journal");

}  // namespace rrr
