// rrr/stream/keyframe_bank: the keyframe bank B_t and its admission rule.
//
// Admission (paper §3.2; official KeyframeRegistry in novelty mode): the first frame offered to
// an empty bank is admitted (it becomes the segment's anchor); otherwise a frame is force-admitted
// when `max_interval` offers passed since the last admission (the counter counts this offer too),
// else admitted when the max cosine of its L2-normalised token to the bank is below tau. In
// interval mode every `interval`-th offer is admitted. When the bank is full (M_max entries, the
// protected anchor not counted) one entry is culled (keyframe_culling) before the new one enters.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "rrr/stream/keyframe_culling.h"
#include "rrr/stream/stream_options.h"

namespace rrr {

struct AdmissionDecision {
  bool admitted = false;
  bool forced = false;            // by max_interval (or as the first entry)
  double max_similarity = -1.0;   // to the bank before admission (-1 when empty)
  std::optional<int64_t> culled;  // frame evicted to make room
};

class KeyframeBank {
 public:
  explicit KeyframeBank(const KeyframeOptions& options) : options_(options) {}

  // Offers an accepted frame. `pair_confidence` are its averaged confidences to the frames it was
  // paired with (only those in the bank are kept); `score` is its initial frame score.
  AdmissionDecision Offer(int64_t frame, const std::vector<double>& token,
                          const std::vector<std::pair<int64_t, double>>& pair_confidence, double score);
  // Official frame score: running max over the frame's outgoing edge scores.
  void UpdateScore(int64_t frame, double edge_score);
  void Clear();

  bool Contains(int64_t frame) const;
  std::vector<int64_t> Frames() const;  // insertion order
  std::size_t size() const { return entries_.size(); }
  const std::vector<BankEntry>& entries() const { return entries_; }
  double MaxSimilarity(const std::vector<double>& summary) const;
  std::size_t MemoryBytes() const;

 private:
  void Insert(int64_t frame, std::vector<double> summary,
              const std::vector<std::pair<int64_t, double>>& pair_confidence, double score,
              AdmissionDecision& decision);

  KeyframeOptions options_;
  std::vector<BankEntry> entries_;
  int64_t offers_ = 0;
  int64_t offers_since_admission_ = 0;
};

// L2-normalised copy; InputError when empty, not finite or zero.
std::vector<double> NormalizeToken(const std::vector<double>& token);

}  // namespace rrr
