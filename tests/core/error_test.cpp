#include "rrr/core/error.h"

#include <gtest/gtest.h>

namespace rrr {
namespace {

TEST(InputError, MessageNamesSourceLocationAndExpectation) {
  const InputError e("poses.txt", "line 7", "found 5 numbers", "8 numbers");
  EXPECT_STREQ(e.what(), "poses.txt:line 7: found 5 numbers (expected 8 numbers)");
  EXPECT_EQ(e.source(), "poses.txt");
  EXPECT_EQ(e.location(), "line 7");
}

TEST(InputError, OmitsEmptyParts) {
  EXPECT_STREQ(InputError("", "", "bad").what(), "bad");
  EXPECT_STREQ(InputError("f.yaml", "", "bad", "good").what(), "f.yaml: bad (expected good)");
}

TEST(Check, ThrowsWithConditionAndMessage) {
  try {
    const int n = 3;
    RRR_CHECK(n == 4) << "n is " << n;
    FAIL() << "RRR_CHECK did not throw";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("n == 4"), std::string::npos);
    EXPECT_NE(what.find("n is 3"), std::string::npos);
  }
}

TEST(Check, PassingCheckDoesNothing) {
  EXPECT_NO_THROW({ RRR_CHECK(1 + 1 == 2) << "never"; });
}

}  // namespace
}  // namespace rrr
