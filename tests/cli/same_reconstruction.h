// tests/cli/same_reconstruction: whether two `rrr reconstruct` output folders hold the same
// reconstruction (a resumed run against an uninterrupted one).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "rrr/io/npz.h"
#include "run_command.h"

namespace rrr::testing {

// The aggregate files byte for byte, and every per-frame file of `expected` in `actual` (the camera
// npz archives by their arrays: a zip entry holds its write time). A failure names the file.
inline void ExpectSameReconstruction(const std::filesystem::path& expected, const std::filesystem::path& actual) {
  namespace fs = std::filesystem;
  for (const char* name : {"trajectory.tum", "keyframes.json", "points.ply", "colmap/cameras.txt", "colmap/images.txt",
                           "colmap/points3D.txt"}) {
    EXPECT_TRUE(ReadWholeFile(expected / name) == ReadWholeFile(actual / name)) << name << " differs";
  }
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(expected)) {
    if (!e.is_regular_file()) continue;
    const fs::path relative = fs::relative(e.path(), expected);
    const std::string top = relative.begin()->string();
    if (top != "depth" && top != "conf" && top != "color" && top != "camera") continue;
    ASSERT_TRUE(fs::exists(actual / relative)) << relative;
    if (top == "camera") {
      const auto a = ReadNpz(e.path().string()), b = ReadNpz((actual / relative).string());
      for (const char* key : {"pose", "intrinsics"}) {
        EXPECT_TRUE(a.at(key).data == b.at(key).data) << relative << " " << key << " differs";
      }
    } else {
      EXPECT_TRUE(ReadWholeFile(e.path()) == ReadWholeFile(actual / relative)) << relative << " differs";
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

}  // namespace rrr::testing
