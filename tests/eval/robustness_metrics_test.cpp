// Tests of eval/robustness_metrics: SR / BFS against hand counts, and the sampler's
// determinism and invariants (prefix clean, clean order kept, distinct draws, counts).
#include "eval/robustness_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "rrr/core/error.h"

namespace rrr {
namespace {

TEST(RobustnessMetrics, ScoreMatchesHandCount) {
  // Stream: C C C D C D D C; decisions: accept, accept, accept, reject, accept, accept, reject, reject.
  // Distractors 3, rejected 2 (positions 3 and 6) -> SR 2/3. Clean 5, accepted 4 -> 0.8.
  const std::vector<bool> is_distractor = {false, false, false, true, false, true, true, false};
  const std::vector<bool> accepted = {true, true, true, false, true, true, false, false};
  const FilteringScore s = ScoreFiltering(is_distractor, accepted);
  EXPECT_EQ(s.num_distractors, 3);
  EXPECT_EQ(s.distractors_rejected, 2);
  EXPECT_EQ(s.num_clean, 5);
  EXPECT_EQ(s.clean_accepted, 4);
  EXPECT_DOUBLE_EQ(s.success_rate, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.clean_accept, 0.8);
  EXPECT_DOUBLE_EQ(s.bfs, 0.5 * 2.0 / 3.0 + 0.4);
  // Rejecting everything: SR 1 but BFS only 0.5.
  const FilteringScore all_rejected = ScoreFiltering(is_distractor, std::vector<bool>(8, false));
  EXPECT_EQ(all_rejected.success_rate, 1.0);
  EXPECT_EQ(all_rejected.bfs, 0.5);
  const FilteringScore average = AverageFilteringScores({s, all_rejected});
  EXPECT_DOUBLE_EQ(average.bfs, (s.bfs + 0.5) / 2.0);
  EXPECT_EQ(average.num_distractors, 6);
  EXPECT_THROW(ScoreFiltering({true}, {true, false}), InputError);
  EXPECT_THROW(ScoreFiltering({false, false}, {true, true}), InputError);
}

TEST(RobustnessMetrics, SamplerIsDeterministicAndKeepsInvariants) {
  for (const auto& [clean, distractors] : {std::pair<int, int>{30, 10}, {30, 50}, {14, 5}, {14, 30}}) {
    DistractorSamplerOptions options;
    options.num_clean = clean;
    options.num_distractors = distractors;
    std::set<std::vector<std::pair<bool, int>>> distinct_streams;
    for (uint64_t seed = 0; seed < 10; ++seed) {
      options.seed = seed;
      const std::vector<StreamFrame> stream = SampleDistractorStream(200, 400, options);
      const std::vector<StreamFrame> again = SampleDistractorStream(200, 400, options);
      ASSERT_EQ(stream.size(), static_cast<size_t>(clean + distractors));
      std::vector<std::pair<bool, int>> flat, flat_again;
      for (const auto& f : stream) flat.emplace_back(f.is_distractor, f.index);
      for (const auto& f : again) flat_again.emplace_back(f.is_distractor, f.index);
      EXPECT_EQ(flat, flat_again) << "seed " << seed;
      distinct_streams.insert(flat);
      for (int i = 0; i < options.calibration_prefix; ++i) EXPECT_FALSE(stream[i].is_distractor);
      int last_clean = -1, num_clean = 0;
      std::set<int> distractor_indices;
      for (const auto& f : stream) {
        if (f.is_distractor) {
          EXPECT_TRUE(distractor_indices.insert(f.index).second);
          EXPECT_LT(f.index, 400);
        } else {
          EXPECT_GT(f.index, last_clean);  // original order, no repeats
          last_clean = f.index;
          ++num_clean;
        }
      }
      EXPECT_EQ(num_clean, clean);
      EXPECT_EQ(static_cast<int>(distractor_indices.size()), distractors);
    }
    EXPECT_EQ(distinct_streams.size(), 10u);  // different seeds give different trials
  }
}

TEST(RobustnessMetrics, SamplerUsesWholePoolsAndRejectsSmallOnes) {
  DistractorSamplerOptions options;
  options.num_clean = 5;
  options.num_distractors = 4;
  const std::vector<StreamFrame> stream = SampleDistractorStream(5, 4, options);
  std::vector<int> clean, distractors;
  for (const auto& f : stream) (f.is_distractor ? distractors : clean).push_back(f.index);
  EXPECT_EQ(clean, (std::vector<int>{0, 1, 2, 3, 4}));
  std::sort(distractors.begin(), distractors.end());
  EXPECT_EQ(distractors, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_THROW(SampleDistractorStream(4, 4, options), InputError);
  EXPECT_THROW(SampleDistractorStream(5, 3, options), InputError);
  options.calibration_prefix = 6;
  EXPECT_THROW(SampleDistractorStream(5, 4, options), InputError);
}

}  // namespace
}  // namespace rrr
