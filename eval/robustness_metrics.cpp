// eval/robustness_metrics: see robustness_metrics.h.
#include "eval/robustness_metrics.h"

#include <algorithm>
#include <numeric>

#include "rrr/core/error.h"
#include "rrr/core/split_mix64.h"

namespace rrr {
namespace {

// k distinct values of [0, n) in draw order: the first k slots of a partial Fisher-Yates shuffle.
std::vector<int> DrawDistinct(int n, int k, SplitMix64& rng) {
  std::vector<int> values(static_cast<size_t>(n));
  std::iota(values.begin(), values.end(), 0);
  for (int i = 0; i < k; ++i) {
    const int j = i + static_cast<int>(rng.Below(static_cast<uint64_t>(n - i)));
    std::swap(values[i], values[j]);
  }
  values.resize(static_cast<size_t>(k));
  return values;
}

}  // namespace

void DistractorSamplerOptions::Check() const {
  if (num_clean < 1) throw InputError("option", "num_clean", "must be at least 1", "N_c >= 1");
  if (num_distractors < 0) throw InputError("option", "num_distractors", "must be >= 0", "N_n >= 0");
  if (calibration_prefix < 0 || calibration_prefix > num_clean) {
    throw InputError("option", "calibration_prefix", "must be in [0, num_clean]",
                     "e.g. 4 (frame 0 + the gate's 3 calibration frames)");
  }
}

std::vector<StreamFrame> SampleDistractorStream(int clean_pool_size, int distractor_pool_size,
                                                const DistractorSamplerOptions& options) {
  options.Check();
  if (clean_pool_size < options.num_clean) {
    throw InputError("clean pool", "", "holds " + std::to_string(clean_pool_size) + " frames",
                     "at least num_clean = " + std::to_string(options.num_clean));
  }
  if (distractor_pool_size < options.num_distractors) {
    throw InputError("distractor pool", "", "holds " + std::to_string(distractor_pool_size) + " frames",
                     "at least num_distractors = " + std::to_string(options.num_distractors));
  }
  SplitMix64 rng(options.seed);
  std::vector<int> clean = DrawDistinct(clean_pool_size, options.num_clean, rng);
  std::sort(clean.begin(), clean.end());
  const std::vector<int> distractors = DrawDistinct(distractor_pool_size, options.num_distractors, rng);
  const int free_slots = options.num_clean - options.calibration_prefix + options.num_distractors;
  std::vector<int> distractor_slots = DrawDistinct(free_slots, options.num_distractors, rng);
  std::vector<int> slot_to_distractor(static_cast<size_t>(free_slots), -1);
  for (int k = 0; k < options.num_distractors; ++k) slot_to_distractor[distractor_slots[k]] = k;

  std::vector<StreamFrame> stream;
  stream.reserve(static_cast<size_t>(options.num_clean + options.num_distractors));
  size_t next_clean = 0;
  for (int i = 0; i < options.calibration_prefix; ++i) stream.push_back({false, clean[next_clean++]});
  for (int slot = 0; slot < free_slots; ++slot) {
    if (slot_to_distractor[slot] >= 0) {
      stream.push_back({true, distractors[slot_to_distractor[slot]]});
    } else {
      stream.push_back({false, clean[next_clean++]});
    }
  }
  RRR_CHECK(next_clean == clean.size()) << "interleaving lost clean frames";
  return stream;
}

FilteringScore ScoreFiltering(const std::vector<bool>& is_distractor, const std::vector<bool>& accepted) {
  if (is_distractor.size() != accepted.size()) {
    throw InputError(
        "filtering decisions", "",
        std::to_string(accepted.size()) + " decisions for " + std::to_string(is_distractor.size()) + " frames",
        "one accept/reject decision per stream frame");
  }
  FilteringScore score;
  for (size_t i = 0; i < is_distractor.size(); ++i) {
    if (is_distractor[i]) {
      ++score.num_distractors;
      score.distractors_rejected += accepted[i] ? 0 : 1;
    } else {
      ++score.num_clean;
      score.clean_accepted += accepted[i] ? 1 : 0;
    }
  }
  if (score.num_distractors == 0 || score.num_clean == 0) {
    throw InputError("filtering decisions", "", "stream has no distractor or no clean frame",
                     "both clean and distractor frames");
  }
  score.success_rate = static_cast<double>(score.distractors_rejected) / score.num_distractors;
  score.clean_accept = static_cast<double>(score.clean_accepted) / score.num_clean;
  score.bfs = 0.5 * score.success_rate + 0.5 * score.clean_accept;
  return score;
}

FilteringScore AverageFilteringScores(const std::vector<FilteringScore>& trials) {
  RRR_CHECK(!trials.empty()) << "average of no trials";
  FilteringScore average;
  for (const FilteringScore& t : trials) {
    average.num_clean += t.num_clean;
    average.num_distractors += t.num_distractors;
    average.clean_accepted += t.clean_accepted;
    average.distractors_rejected += t.distractors_rejected;
    average.success_rate += t.success_rate;
    average.clean_accept += t.clean_accept;
    average.bfs += t.bfs;
  }
  const double n = static_cast<double>(trials.size());
  average.success_rate /= n;
  average.clean_accept /= n;
  average.bfs /= n;
  return average;
}

}  // namespace rrr
