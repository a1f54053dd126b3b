// tests/fuzz/run_outputs_fuzzer: the evaluators' readers of `rrr reconstruct` output files and of
// other methods' decision files -- keyframes.json (ReadKeyframesEvents, ReadOutputStreamFrames,
// ReadKeyframesDecisions), run_stats.jsonl (ReadRunStats), eval_run.json (ReadSequenceRunStats)
// and decisions.txt (ReadDecisions). The input is written to a scratch file under each name and
// read by each reader; every value returned is read.
#include <nlohmann/json.hpp>

#include "eval/benchmark_common.h"
#include "eval/benchmark_pose.h"
#include "eval/benchmark_robustness.h"
#include "rrr/core/error.h"
#include "tests/fuzz/fuzz_target.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = rrr::fuzz::Bytes(data, size);
  const std::string keyframes = rrr::fuzz::WriteScratch("keyframes.json", bytes);
  try {
    const auto events = rrr::ReadKeyframesEvents(keyframes);
    rrr::fuzz::Touch(static_cast<double>(events.size()));
  } catch (const rrr::InputError&) {
  }
  try {
    for (int64_t f : rrr::ReadOutputStreamFrames(keyframes)) rrr::fuzz::Touch(static_cast<double>(f));
  } catch (const rrr::InputError&) {
  }
  for (std::size_t frames : {std::size_t{1}, std::size_t{7}, std::size_t{64}}) {
    try {
      for (bool a : rrr::ReadKeyframesDecisions(keyframes, frames)) rrr::fuzz::Touch(a);
    } catch (const rrr::InputError&) {
    }
  }
  try {
    const rrr::SequenceRunStats s = rrr::ReadRunStats(rrr::fuzz::WriteScratch("run_stats.jsonl", bytes));
    rrr::fuzz::Touch(s.frames_per_second + s.peak_resident_mb);
  } catch (const rrr::InputError&) {
  }
  try {
    rrr::fuzz::WriteScratch("eval_run.json", bytes);
    const rrr::SequenceRunStats s = rrr::ReadSequenceRunStats(rrr::fuzz::ScratchPath(""));
    rrr::fuzz::Touch(s.frames_per_second + s.peak_resident_mb);
  } catch (const rrr::InputError&) {
  }
  try {
    for (bool a : rrr::ReadDecisions(rrr::fuzz::WriteScratch("decisions.txt", bytes))) rrr::fuzz::Touch(a);
  } catch (const rrr::InputError&) {
  }
  return 0;
}
