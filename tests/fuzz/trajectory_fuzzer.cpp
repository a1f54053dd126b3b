// tests/fuzz/trajectory_fuzzer: TUM and KITTI trajectory text (rrr/io/trajectory_io.h); the input is
// tried as both, and every pose of a parsed trajectory is read.
#include "rrr/core/error.h"
#include "rrr/io/trajectory_io.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

void TouchTrajectory(const rrr::Trajectory& t) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    rrr::fuzz::Touch(t.timestamps[i] + t.world_from_cam[i].translation().sum() + t.world_from_cam[i].rotation().sum());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = rrr::fuzz::Bytes(data, size);
  try {
    TouchTrajectory(rrr::ParseTumTrajectory(text, "fuzz.tum"));
  } catch (const rrr::InputError&) {
  }
  try {
    TouchTrajectory(rrr::ParseKittiTrajectory(text, "fuzz.kitti"));
  } catch (const rrr::InputError&) {
  }
  return 0;
}
