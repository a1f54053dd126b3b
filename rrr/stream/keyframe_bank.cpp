#include "rrr/stream/keyframe_bank.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "rrr/core/error.h"

namespace rrr {

std::vector<double> NormalizeToken(const std::vector<double>& token) {
  if (token.empty()) throw InputError("frame token", "", "empty", "a non-empty feature vector");
  double n = 0.0;
  for (double x : token) {
    if (!std::isfinite(x)) throw InputError("frame token", "", "not finite", "finite values");
    n += x * x;
  }
  if (!(n > 0.0)) throw InputError("frame token", "", "zero vector", "a non-zero feature vector");
  std::vector<double> out(token);
  const double inv = 1.0 / std::sqrt(n);
  for (double& x : out) x *= inv;
  return out;
}

double KeyframeBank::MaxSimilarity(const std::vector<double>& summary) const {
  double best = -1.0;
  for (const BankEntry& e : entries_) {
    if (e.summary.size() != summary.size()) {
      throw InputError("frame token", "", "length " + std::to_string(summary.size()) + " differs from the bank's",
                       std::to_string(e.summary.size()) + " values");
    }
    double s = 0.0;
    for (std::size_t i = 0; i < summary.size(); ++i) s += summary[i] * e.summary[i];
    best = std::max(best, s);
  }
  return best;
}

AdmissionDecision KeyframeBank::Offer(int64_t frame, const std::vector<double>& token,
                                      const std::vector<std::pair<int64_t, double>>& pair_confidence, double score) {
  AdmissionDecision d;
  std::vector<double> summary = NormalizeToken(token);
  ++offers_;
  ++offers_since_admission_;
  if (entries_.empty()) {
    d.forced = true;
    Insert(frame, std::move(summary), pair_confidence, score, d);
    return d;
  }
  d.max_similarity = MaxSimilarity(summary);
  bool admit = false;
  if (options_.admission == KeyframeAdmission::kInterval) {
    admit = offers_ % options_.interval == 0;
  } else if (offers_since_admission_ >= options_.max_interval) {
    admit = d.forced = true;
  } else {
    admit = d.max_similarity < options_.novelty_threshold;
  }
  if (admit) Insert(frame, std::move(summary), pair_confidence, score, d);
  return d;
}

void KeyframeBank::Insert(int64_t frame, std::vector<double> summary,
                          const std::vector<std::pair<int64_t, double>>& pair_confidence, double score,
                          AdmissionDecision& d) {
  std::size_t counted = 0;
  for (const BankEntry& e : entries_) counted += (options_.protect_anchor && e.is_anchor) ? 0 : 1;
  if (counted >= static_cast<std::size_t>(options_.max_keyframes)) {
    const int victim = SelectCullVictim(entries_, options_.culling, options_.protect_anchor);
    RRR_CHECK(victim >= 0);
    const int64_t gone = entries_[victim].frame;
    d.culled = gone;
    entries_.erase(entries_.begin() + victim);
    for (BankEntry& e : entries_) {
      auto& p = e.pair_confidence;
      p.erase(std::remove_if(p.begin(), p.end(), [&](const auto& x) { return x.first == gone; }), p.end());
    }
  }
  BankEntry entry;
  entry.frame = frame;
  entry.summary = std::move(summary);
  entry.score = score;
  entry.is_anchor = entries_.empty();
  for (const auto& [other, conf] : pair_confidence) {
    for (BankEntry& e : entries_) {
      if (e.frame != other) continue;
      entry.pair_confidence.emplace_back(other, conf);
      e.pair_confidence.emplace_back(frame, conf);
    }
  }
  entries_.push_back(std::move(entry));
  d.admitted = true;
  offers_since_admission_ = 0;
}

void KeyframeBank::UpdateScore(int64_t frame, double edge_score) {
  for (BankEntry& e : entries_) {
    if (e.frame == frame) e.score = std::max(e.score, edge_score);
  }
}

void KeyframeBank::Clear() {
  entries_.clear();
  offers_ = 0;
  offers_since_admission_ = 0;
}

bool KeyframeBank::Contains(int64_t frame) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const BankEntry& e) { return e.frame == frame; });
}

std::vector<int64_t> KeyframeBank::Frames() const {
  std::vector<int64_t> ids;
  for (const BankEntry& e : entries_) ids.push_back(e.frame);
  return ids;
}

std::size_t KeyframeBank::MemoryBytes() const {
  std::size_t bytes = entries_.capacity() * sizeof(BankEntry);
  for (const BankEntry& e : entries_) {
    bytes += e.summary.capacity() * sizeof(double) + e.pair_confidence.capacity() * sizeof(std::pair<int64_t, double>);
  }
  return bytes;
}

}  // namespace rrr
