// Tests of rrr/io/image_io: RGB order, 8/16-bit PNG round trips (exact), JPEG round trip
// (lossy, close), bit-depth and channel validation, corrupt files.
#include "rrr/io/image_io.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

Image8 Gradient(int w, int h) {
  Image8 image(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = image.Row(y) + 3 * x;
      p[0] = static_cast<uint8_t>(200);    // R
      p[1] = static_cast<uint8_t>(4 * x);  // G
      p[2] = static_cast<uint8_t>(8 * y);  // B
    }
  }
  return image;
}

TEST(ImageIo, Png8RoundTripIsExactAndRgb) {
  TempDir dir;
  const Image8 image = Gradient(16, 8);
  WriteImage8(dir.Sub("a.png"), image);
  const Image8 back = ReadImageRgb8(dir.Sub("a.png"));
  EXPECT_EQ(back.width, 16);
  EXPECT_EQ(back.height, 8);
  EXPECT_EQ(back.channels, 3);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_EQ(back.Row(0)[0], 200);  // red stays first: RGB in, RGB out
}

TEST(ImageIo, JpegRoundTripIsClose) {
  TempDir dir;
  const Image8 image = Gradient(32, 32);
  WriteImage8(dir.Sub("a.jpg"), image);
  const Image8 back = ReadImageRgb8(dir.Sub("a.jpg"));
  ASSERT_EQ(back.pixels.size(), image.pixels.size());
  double error = 0.0;
  for (size_t i = 0; i < image.pixels.size(); ++i) error += std::abs(int(back.pixels[i]) - int(image.pixels[i]));
  EXPECT_LT(error / image.pixels.size(), 3.0);
  EXPECT_GT(back.Row(16)[48], 150);  // R of pixel 16 stays high (not swapped with B)
}

TEST(ImageIo, Png16RoundTripAndDepthValidation) {
  TempDir dir;
  Image16 depth;
  depth.width = 5;
  depth.height = 3;
  for (int i = 0; i < 15; ++i) depth.pixels.push_back(static_cast<uint16_t>(i * 4000 + 1));
  WriteImage16(dir.Sub("d.png"), depth);
  const Image16 back = ReadImage16(dir.Sub("d.png"));
  EXPECT_EQ(back.pixels, depth.pixels);
  EXPECT_THROW(ReadImageRgb8(dir.Sub("d.png")), InputError);  // no silent 16 -> 8 bit conversion
  EXPECT_THROW(ReadImageGray8(dir.Sub("d.png")), InputError);
  WriteImage8(dir.Sub("c.png"), Gradient(4, 4));
  EXPECT_THROW(ReadImage16(dir.Sub("c.png")), InputError);
  EXPECT_THROW(ReadImageGray8(dir.Sub("c.png")), InputError);
  EXPECT_THROW(WriteImage16(dir.Sub("d.jpg"), depth), InputError);
}

TEST(ImageIo, GrayReadsAndReplicatesToRgb) {
  TempDir dir;
  Image8 gray(3, 2, 1);
  for (size_t i = 0; i < gray.pixels.size(); ++i) gray.pixels[i] = static_cast<uint8_t>(40 * i);
  WriteImage8(dir.Sub("g.png"), gray);
  EXPECT_EQ(ReadImageGray8(dir.Sub("g.png")).pixels, gray.pixels);
  const Image8 rgb = ReadImageRgb8(dir.Sub("g.png"));
  EXPECT_EQ(rgb.channels, 3);
  EXPECT_EQ(rgb.Row(1)[3 * 2 + 1], 200);
}

TEST(ImageIo, CorruptAndMissingFilesAreInputErrors) {
  TempDir dir;
  WriteImage8(dir.Sub("a.png"), Gradient(16, 16));
  const std::string bytes = ReadFileToString(dir.Sub("a.png"));
  WriteFileAtomic(dir.Sub("garbage.png"), "this is not an image");
  WriteFileAtomic(dir.Sub("empty.png"), "");
  WriteFileAtomic(dir.Sub("half.png"), bytes.substr(0, 40));
  for (const char* name : {"garbage.png", "empty.png", "half.png", "missing.png"}) {
    try {
      ReadImageRgb8(dir.Sub(name));
      ADD_FAILURE() << "decoded " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(WriteImage8(dir.Sub("a.bmp"), Gradient(2, 2)), InputError);
}

}  // namespace
}  // namespace rrr
