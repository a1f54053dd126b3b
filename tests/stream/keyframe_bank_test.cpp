// Admission and culling decisions on hand-made tokens and confidences.
#include "rrr/stream/keyframe_bank.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rrr/core/error.h"

namespace rrr {
namespace {

// A unit 2-D token at `degrees`: the cosine between two tokens is cos(angle difference).
std::vector<double> Token(double degrees) {
  const double a = degrees * M_PI / 180.0;
  return {std::cos(a), std::sin(a)};
}

TEST(Admission, NoveltyBelowTau) {
  KeyframeOptions o;  // tau 0.98: cos(11.48 deg) = 0.98
  KeyframeBank bank(o);
  EXPECT_TRUE(bank.Offer(0, Token(0), {}, 1.0).admitted);  // first frame always
  const AdmissionDecision near = bank.Offer(1, Token(10), {}, 1.0);
  EXPECT_FALSE(near.admitted);
  EXPECT_NEAR(near.max_similarity, std::cos(10 * M_PI / 180), 1e-15);
  EXPECT_TRUE(bank.Offer(2, Token(12), {}, 1.0).admitted);
  // Max over the bank: 20 deg is 8 deg from frame 2.
  EXPECT_FALSE(bank.Offer(3, Token(20), {}, 1.0).admitted);
  EXPECT_EQ(bank.Frames(), (std::vector<int64_t>{0, 2}));
}

TEST(Admission, ForcedAfterMaxInterval) {
  KeyframeOptions o;
  o.max_interval = 3;
  KeyframeBank bank(o);
  bank.Offer(0, Token(0), {}, 1.0);
  EXPECT_FALSE(bank.Offer(1, Token(1), {}, 1.0).admitted);
  EXPECT_FALSE(bank.Offer(2, Token(1), {}, 1.0).admitted);
  const AdmissionDecision d = bank.Offer(3, Token(1), {}, 1.0);  // third offer since the last admission
  EXPECT_TRUE(d.admitted);
  EXPECT_TRUE(d.forced);
  EXPECT_FALSE(bank.Offer(4, Token(1), {}, 1.0).admitted);
  EXPECT_EQ(bank.Frames(), (std::vector<int64_t>{0, 3}));
}

TEST(Culling, UtilityIsDistinctivenessTimesConfidence) {
  std::vector<BankEntry> e(3);
  e[0] = {10, Token(0), 0.0, false, {{11, 2.0}, {12, 1.0}}};
  e[1] = {11, Token(30), 0.0, false, {{10, 2.0}, {12, 0.5}}};
  e[2] = {12, Token(40), 0.0, false, {{10, 1.0}, {11, 0.5}}};
  const std::vector<double> u = KeyframeUtilities(e);
  const double c30 = 1 - std::cos(30 * M_PI / 180), c10 = 1 - std::cos(10 * M_PI / 180);
  EXPECT_NEAR(u[0], c30 * 2.0, 1e-15);  // closest other is 11 (30 deg); best pair 2.0
  EXPECT_NEAR(u[1], c10 * 2.0, 1e-15);  // closest other is 12 (10 deg)
  EXPECT_NEAR(u[2], c10 * 1.0, 1e-15);
  EXPECT_EQ(SelectCullVictim(e, KeyframeCulling::kUtility, true), 2);
  // Score culling: the lowest score; ties go to the oldest frame.
  e[0].score = 0.7, e[1].score = 0.5, e[2].score = 0.5;
  EXPECT_EQ(SelectCullVictim(e, KeyframeCulling::kScore, false), 1);
  // A protected anchor is never culled even with the lowest value.
  e[0].is_anchor = true;
  e[0].score = 0.1;
  EXPECT_EQ(SelectCullVictim(e, KeyframeCulling::kScore, true), 1);
  EXPECT_EQ(SelectCullVictim(e, KeyframeCulling::kScore, false), 0);
}

TEST(Culling, FullBankCullsBeforeAdmitting) {
  KeyframeOptions o;
  o.max_keyframes = 2;  // the protected anchor does not count
  KeyframeBank bank(o);
  bank.Offer(0, Token(0), {}, 1.0);
  bank.Offer(1, Token(20), {{0, 1.0}}, 1.0);
  bank.Offer(2, Token(40), {{0, 0.5}, {1, 3.0}}, 1.0);
  ASSERT_EQ(bank.Frames(), (std::vector<int64_t>{0, 1, 2}));
  // u_1 = (1 - cos 20) * 3.0, u_2 = (1 - cos 20) * 3.0: tie -> the older frame 1 goes.
  const AdmissionDecision d = bank.Offer(3, Token(80), {{2, 1.0}}, 1.0);
  EXPECT_TRUE(d.admitted);
  ASSERT_TRUE(d.culled.has_value());
  EXPECT_EQ(*d.culled, 1);
  EXPECT_EQ(bank.Frames(), (std::vector<int64_t>{0, 2, 3}));
  // Pair confidences to the culled frame are gone: frame 2 keeps only its pairs to 0 and 3.
  EXPECT_EQ(bank.entries()[1].pair_confidence.size(), 2u);
}

TEST(Admission, RejectsBadTokens) {
  KeyframeBank bank{KeyframeOptions()};
  EXPECT_THROW(bank.Offer(0, {}, {}, 1.0), InputError);
  EXPECT_THROW(bank.Offer(0, {0.0, 0.0}, {}, 1.0), InputError);
  bank.Offer(0, Token(0), {}, 1.0);
  EXPECT_THROW(bank.Offer(1, {1.0, 0.0, 0.0}, {}, 1.0), InputError);  // length differs
}

}  // namespace
}  // namespace rrr
