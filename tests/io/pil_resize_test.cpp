// Pillow-exact resampling and the official R^3 preprocessing, against arrays that Pillow 9.4
// produced (tests/data/pil_reference/make_reference.py).
#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "rrr/io/image_preprocess.h"
#include "rrr/io/npy.h"
#include "rrr/io/pil_resize.h"

namespace rrr {
namespace {

const std::string kDir = std::string(RRR_TEST_DATA_DIR) + "/pil_reference/";

Image8 LoadImage(const std::string& name) {
  const NpyArray a = ReadNpy(kDir + name);
  EXPECT_EQ(a.dtype, "|u1");
  EXPECT_EQ(a.shape.size(), 3u);
  Image8 image(static_cast<int>(a.shape[1]), static_cast<int>(a.shape[0]), static_cast<int>(a.shape[2]));
  image.pixels = a.data;
  return image;
}

void ExpectIdentical(const Image8& ours, const Image8& reference) {
  ASSERT_EQ(ours.width, reference.width);
  ASSERT_EQ(ours.height, reference.height);
  ASSERT_EQ(ours.channels, reference.channels);
  int mismatches = 0;
  for (size_t i = 0; i < ours.pixels.size(); ++i) mismatches += ours.pixels[i] != reference.pixels[i];
  EXPECT_EQ(mismatches, 0) << "of " << ours.pixels.size() << " bytes";
}

TEST(PilResize, MatchesPillowBitForBit) {
  const Image8 source = LoadImage("src_97x61.npy");
  ExpectIdentical(PilResize(source, 50, 31, PilFilter::kLanczos), LoadImage("lanczos_50x31.npy"));
  ExpectIdentical(PilResize(source, 130, 83, PilFilter::kBicubic), LoadImage("bicubic_130x83.npy"));
  ExpectIdentical(PilResize(source, 64, 40, PilFilter::kBilinear), LoadImage("bilinear_64x40.npy"));
  ExpectIdentical(PilResize(source, 97, 30, PilFilter::kLanczos), LoadImage("lanczos_97x30.npy"));
  ExpectIdentical(PilResize(source, 41, 77, PilFilter::kNearest), LoadImage("nearest_41x77.npy"));
  ExpectIdentical(PilResize(source, 97, 61, PilFilter::kLanczos), source);
}

TEST(R3Preprocess, MatchesTheOfficialLoadImages) {
  for (const char* size : {"200x150", "90x60", "100x100", "189x107"}) {
    SCOPED_TRACE(size);
    const PreprocessedImage out = PreprocessLikeR3(LoadImage(std::string("pre_src_") + size + ".npy"), 126);
    ExpectIdentical(out.rgb, LoadImage(std::string("pre_out_") + size + ".npy"));
    EXPECT_EQ(out.rgb.width % 14, 0);
    // The official rule crops square images to 4:3 without rounding to the patch size: at
    // size 126 that is 94 rows (at the demo's 504 it is 378 = 27 x 14).
    if (std::string(size) != "100x100") {
      EXPECT_EQ(out.rgb.height % 14, 0);
    }
  }
}

TEST(R3Preprocess, GeometryOfTheTransform) {
  // 200x150 -> 126x94 (round(94.5) = 94: ties to even) -> crop to 126x84 from row 5.
  const PreprocessedImage out = PreprocessLikeR3(LoadImage("pre_src_200x150.npy"), 126);
  EXPECT_EQ(out.resized_width, 126);
  EXPECT_EQ(out.resized_height, 94);
  EXPECT_EQ(out.crop_left, 0);
  EXPECT_EQ(out.crop_top, 5);
  const PinholeIntrinsics k = out.Transform(PinholeIntrinsics{200.0, 200.0, 100.0, 75.0});
  EXPECT_DOUBLE_EQ(k.fx, 126.0);
  EXPECT_DOUBLE_EQ(k.cy, 75.0 * 94.0 / 150.0 - 5.0);
  EXPECT_EQ(PythonRound(2.5), 2);
  EXPECT_EQ(PythonRound(3.5), 4);
  EXPECT_EQ(PythonRound(-0.5), 0);
  EXPECT_EQ(PythonRound(2.4999), 2);
}

TEST(R3Preprocess, NormalisationMatchesTheFloat32Chain) {
  const Image8 image = LoadImage("pre_out_200x150.npy");
  const std::vector<float> ours = NormalizeForNetwork(image);
  const std::vector<float> reference = ReadNpy(kDir + "normalized_200x150.npy").ToFloat32();
  ASSERT_EQ(ours.size(), reference.size());
  for (size_t i = 0; i < ours.size(); ++i) ASSERT_EQ(ours[i], reference[i]) << i;
}

TEST(R3Preprocess, BadImagesAreErrors) {
  EXPECT_THROW(PreprocessLikeR3(Image8(), 126), InputError);
  EXPECT_THROW(PreprocessLikeR3(Image8(4, 4, 1), 126), InputError);
  EXPECT_THROW(PreprocessLikeR3(Image8(2, 200, 3), 126), InputError);  // 1 px wide after resizing
  EXPECT_THROW(PilResize(Image8(4, 4, 3), 0, 3, PilFilter::kBicubic), InputError);
}

}  // namespace
}  // namespace rrr
