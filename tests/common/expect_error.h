// tests/common/expect_error: "this call is refused, and its message says why" in one line, for the
// many tests that check an InputError's text (shared by every suite).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rrr/core/error.h"

namespace rrr::testing {

// `call` must throw an InputError whose message holds every one of `fragments`; `what_for` names the
// case in the failure messages.
template <typename Call>
void ExpectInputErrorMentions(Call&& call, const std::vector<std::string>& fragments, const std::string& what_for) {
  try {
    call();
    ADD_FAILURE() << "no error for " << what_for;
  } catch (const InputError& e) {
    const std::string what = e.what();
    for (const std::string& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what_for << ": " << what;
  }
}

}  // namespace rrr::testing
