// tests/fuzz/options_fuzzer: the YAML options layer (rrr/core/options.h) on a real options tree,
// the streaming back-end's (rrr/stream/stream_options.h: sections, ints, doubles, bools, strings,
// the nested refine options). The input is applied as a YAML config file and, line by line, as
// --set name=value overrides; each result is checked (Check()) and written back to YAML, which must
// load again to the same tree.
#include <sstream>
#include <vector>

#include "rrr/core/error.h"
#include "rrr/core/options.h"
#include "rrr/stream/stream_options.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

// A tree that passed Check() round-trips through its YAML text; a difference is a finding.
void CheckRoundTrip(rrr::StreamOptions& options) {
  const std::string yaml = rrr::ToYaml(options);
  rrr::StreamOptions again;
  rrr::ApplyYamlText(rrr::VisitOf(again), yaml, "round trip");
  if (rrr::ToYaml(again) != yaml) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = rrr::fuzz::Bytes(data, size);
  try {
    rrr::StreamOptions options;
    rrr::ApplyYamlText(rrr::VisitOf(options), text, "fuzz.yaml");
    options.Check();
    CheckRoundTrip(options);
  } catch (const rrr::InputError&) {
  }
  try {
    std::vector<std::string> assignments;
    std::stringstream lines(text);
    for (std::string line; std::getline(lines, line);) assignments.push_back(line);
    rrr::StreamOptions options;
    rrr::ApplyOverrides(rrr::VisitOf(options), assignments);
    options.Check();
    CheckRoundTrip(options);
  } catch (const rrr::InputError&) {
  }
  return 0;
}
