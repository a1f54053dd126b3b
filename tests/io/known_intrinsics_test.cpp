// `--intrinsics` in each form users hold: four values, a 3x3 matrix file (text, .npy), a COLMAP
// cameras.txt / cameras.bin (pixel centres moved by -0.5), and the errors bad ones get.
#include "rrr/io/known_intrinsics.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/colmap_model.h"
#include "rrr/io/npy.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

void ExpectIntrinsics(const KnownIntrinsics& k, double fx, double fy, double cx, double cy) {
  EXPECT_DOUBLE_EQ(k.intrinsics.fx, fx);
  EXPECT_DOUBLE_EQ(k.intrinsics.fy, fy);
  EXPECT_DOUBLE_EQ(k.intrinsics.cx, cx);
  EXPECT_DOUBLE_EQ(k.intrinsics.cy, cy);
}

std::string ErrorOf(const std::string& argument) {
  try {
    ParseKnownIntrinsics(argument);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(KnownIntrinsics, EachFormGivesTheSameCamera) {
  testing::TempDir dir("rrr_known_intrinsics");
  ExpectIntrinsics(ParseKnownIntrinsics("500,510,320,240"), 500, 510, 320, 240);
  EXPECT_EQ(ParseKnownIntrinsics("500,510,320,240").form, "values");

  const std::string text = (dir.path() / "K.txt").string();
  WriteFileAtomic(text, "# calibration\n500 0 320\n0 510 240\n0 0 1\n");
  ExpectIntrinsics(ParseKnownIntrinsics(text), 500, 510, 320, 240);
  WriteFileAtomic(text, "[[500, 0, 320], [0, 510, 240], [0, 0, 1]]\n");  // numpy's / Python's print
  ExpectIntrinsics(ParseKnownIntrinsics(text), 500, 510, 320, 240);

  const std::string npy = (dir.path() / "K.npy").string();
  const double k[9] = {500, 0, 320, 0, 510, 240, 0, 0, 1};
  WriteNpy(npy, MakeNpyFloat64({3, 3}, k));
  ExpectIntrinsics(ParseKnownIntrinsics(npy), 500, 510, 320, 240);

  // COLMAP: pixel centres at +0.5, so its principal point 320.5 is rrr's 320.
  fs::create_directories(dir.path() / "sparse");
  ColmapModel model;
  ColmapCamera camera;
  camera.camera_id = 1;
  camera.model = "PINHOLE";
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 510, 320.5, 240.5};
  model.cameras[1] = camera;
  WriteColmapModelText((dir.path() / "sparse").string(), model);
  const KnownIntrinsics colmap = ParseKnownIntrinsics((dir.path() / "sparse" / "cameras.txt").string());
  ExpectIntrinsics(colmap, 500, 510, 320, 240);
  EXPECT_EQ(colmap.width, 640);
  EXPECT_EQ(colmap.form, "colmap");
  // A radial model with zero distortion is a pinhole camera; binary as well.
  camera.model = "SIMPLE_RADIAL";
  camera.params = {500, 320.5, 240.5, 0.0};
  model.cameras[1] = camera;
  model.cameras[2] = camera;
  model.cameras[2].camera_id = 2;
  WriteColmapModelBinary((dir.path() / "sparse").string(), model);
  ExpectIntrinsics(ParseKnownIntrinsics((dir.path() / "sparse" / "cameras.bin").string()), 500, 500, 320, 240);
}

TEST(KnownIntrinsics, BadInputsNameTheProblem) {
  testing::TempDir dir("rrr_known_intrinsics_bad");
  EXPECT_NE(ErrorOf("500,510,320").find("3 values"), std::string::npos);
  EXPECT_NE(ErrorOf("500,x,320,240").find("--intrinsics"), std::string::npos);
  EXPECT_NE(ErrorOf("-500,510,320,240").find("focal length not positive"), std::string::npos);
  const std::string text = (dir.path() / "K.txt").string();
  WriteFileAtomic(text, "500 0 320\n0 510 240\n");
  EXPECT_NE(ErrorOf(text).find("6 numbers"), std::string::npos);
  WriteFileAtomic(text, "500 2 320\n0 510 240\n0 0 1\n");
  EXPECT_NE(ErrorOf(text).find("without skew"), std::string::npos);
  ColmapModel model;
  ColmapCamera camera;
  camera.camera_id = 1;
  camera.model = "OPENCV";
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 510, 320.5, 240.5, -0.1, 0.01, 0, 0};
  model.cameras[1] = camera;
  WriteColmapModelText(dir.path().string(), model);
  EXPECT_NE(ErrorOf((dir.path() / "cameras.txt").string()).find("non-zero distortion"), std::string::npos);
  camera.model = "PINHOLE";
  camera.params = {500, 510, 320.5, 240.5};
  model.cameras[1] = camera;
  camera.camera_id = 2;
  camera.params[0] = 600;
  model.cameras[2] = camera;
  WriteColmapModelText(dir.path().string(), model);
  EXPECT_NE(ErrorOf((dir.path() / "cameras.txt").string()).find("differs from camera 1"), std::string::npos);
}

}  // namespace
}  // namespace rrr
