// Tests of rrr/io/colmap_model: COLMAP's documented text example, hand-built binary bytes,
// text and binary round trips, cross-format equality, and malformed files.
#include "rrr/io/colmap_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstring>
#include <filesystem>
#include <random>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

// The example of COLMAP's "Output Format" documentation (abridged).
const char kCamerasTxt[] =
    "# Camera list with one line of data per camera:\n"
    "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
    "# Number of cameras: 3\n"
    "1 SIMPLE_PINHOLE 3072 2304 2559.81 1536 1152\n"
    "2 PINHOLE 3072 2304 2560.56 2560.56 1536 1152\n"
    "3 SIMPLE_RADIAL 3072 2304 2559.69 1536 1152 -0.0218531\n";
const char kImagesTxt[] =
    "# Image list with two lines of data per image:\n"
    "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
    "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
    "# Number of images: 2, mean observations per image: 2\n"
    "1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 P1180141.JPG\n"
    "2362.39 248.498 58396 1784.7 268.254 59027 1784.7 268.254 -1\n"
    "2 0.851778 0.0165021 0.503764 -0.142958 -0.737431 1.02973 3.74354 1 dir with space/P1180142.JPG\n"
    "\n";
const char kPointsTxt[] =
    "# 3D point list with one line of data per point:\n"
    "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
    "# Number of points: 2, mean track length: 2\n"
    "63390 1.67241 0.292931 -0.316816 115 121 122 1.33927 16 6542 15 7345\n"
    "63376 2.01848 0.108877 -0.0260841 102 209 250 1.73449 16 6519\n";

TEST(ColmapModel, ParsesDocumentedTextExample) {
  const auto cameras = ParseColmapCamerasText(kCamerasTxt, "cameras.txt");
  ASSERT_EQ(cameras.size(), 3u);
  EXPECT_EQ(cameras.at(2).model, "PINHOLE");
  EXPECT_EQ(cameras.at(2).width, 3072);
  EXPECT_EQ(cameras.at(2).params, (std::vector<double>{2560.56, 2560.56, 1536, 1152}));
  EXPECT_EQ(cameras.at(3).params.back(), -0.0218531);
  const auto images = ParseColmapImagesText(kImagesTxt, "images.txt");
  ASSERT_EQ(images.size(), 2u);
  const ColmapImage& first = images.at(1);
  EXPECT_EQ(first.qvec[0], 0.851773);
  EXPECT_EQ(first.tvec[2], 3.74354);
  EXPECT_EQ(first.name, "P1180141.JPG");
  ASSERT_EQ(first.points2D.size(), 3u);
  EXPECT_EQ(first.points2D[0].point3D_id, 58396);
  EXPECT_EQ(first.points2D[2].point3D_id, -1);
  EXPECT_EQ(images.at(2).name, "dir with space/P1180142.JPG");
  EXPECT_TRUE(images.at(2).points2D.empty());
  const auto points = ParseColmapPoints3DText(kPointsTxt, "points3D.txt");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points.at(63390).rgb, (std::array<uint8_t, 3>{115, 121, 122}));
  EXPECT_EQ(points.at(63390).track, (std::vector<std::pair<int, int>>{{16, 6542}, {15, 7345}}));
  EXPECT_EQ(points.at(63376).xyz, Eigen::Vector3d(2.01848, 0.108877, -0.0260841));
}

TEST(ColmapModel, CamFromWorldUsesWxyzQuaternion) {
  ColmapImage image;
  // 90 degrees about z: qw = cos 45, qz = sin 45.
  image.qvec = {std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};
  image.tvec = Eigen::Vector3d(1, 2, 3);
  const Rigid3 cam_from_world = image.CamFromWorld();
  const Eigen::Vector3d p = cam_from_world.rotation() * Eigen::Vector3d(1, 0, 0) + cam_from_world.translation();
  EXPECT_NEAR((p - Eigen::Vector3d(1, 3, 3)).norm(), 0.0, 1e-15);
  ColmapImage back;
  back.SetCamFromWorld(cam_from_world);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(back.qvec[k], image.qvec[k], 1e-15);
}

TEST(ColmapModel, BinaryLayoutMatchesColmap) {
  // One PINHOLE camera by hand: uint64 count, int32 id, int32 model id 1, uint64 w, uint64 h, 4 doubles.
  std::string bytes;
  auto put = [&](const auto& v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put(uint64_t{1});
  put(int32_t{7});
  put(int32_t{1});
  put(uint64_t{640});
  put(uint64_t{480});
  for (double v : {500.0, 510.0, 320.0, 240.0}) put(v);
  const auto cameras = ParseColmapCamerasBinary(bytes, "cameras.bin");
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras.at(7).model, "PINHOLE");
  EXPECT_EQ(cameras.at(7).height, 480);
  EXPECT_EQ(cameras.at(7).params[1], 510.0);
  TempDir dir;
  ColmapModel model;
  model.cameras = cameras;
  WriteColmapModelBinary(dir.Sub("m"), model);
  EXPECT_EQ(ReadFileToString(dir.Sub("m") + "/cameras.bin"), bytes);
}

ColmapModel SampleModel() {
  ColmapModel model;
  model.cameras = ParseColmapCamerasText(kCamerasTxt, "cameras.txt");
  model.images = ParseColmapImagesText(kImagesTxt, "images.txt");
  model.points3D = ParseColmapPoints3DText(kPointsTxt, "points3D.txt");
  model.points3D.at(63376).error = 1.0 / 3.0;  // a value that needs all 17 digits
  return model;
}

void ExpectSameModel(const ColmapModel& a, const ColmapModel& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, c] : a.cameras) {
    EXPECT_EQ(c.model, b.cameras.at(id).model);
    EXPECT_EQ(c.width, b.cameras.at(id).width);
    EXPECT_EQ(c.params, b.cameras.at(id).params);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, im] : a.images) {
    const ColmapImage& o = b.images.at(id);
    EXPECT_EQ(im.qvec, o.qvec);
    EXPECT_EQ(im.tvec, o.tvec);
    EXPECT_EQ(im.name, o.name);
    EXPECT_EQ(im.camera_id, o.camera_id);
    ASSERT_EQ(im.points2D.size(), o.points2D.size());
    for (size_t k = 0; k < im.points2D.size(); ++k) {
      EXPECT_EQ(im.points2D[k].x, o.points2D[k].x);
      EXPECT_EQ(im.points2D[k].point3D_id, o.points2D[k].point3D_id);
    }
  }
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  for (const auto& [id, p] : a.points3D) {
    EXPECT_EQ(p.xyz, b.points3D.at(id).xyz);
    EXPECT_EQ(p.rgb, b.points3D.at(id).rgb);
    EXPECT_EQ(p.error, b.points3D.at(id).error);
    EXPECT_EQ(p.track, b.points3D.at(id).track);
  }
}

TEST(ColmapModel, TextAndBinaryRoundTrips) {
  TempDir dir;
  const ColmapModel model = SampleModel();
  WriteColmapModelText(dir.Sub("txt"), model);
  WriteColmapModelBinary(dir.Sub("bin"), model);
  const ColmapModel from_text = ReadColmapModel(dir.Sub("txt"));
  const ColmapModel from_binary = ReadColmapModel(dir.Sub("bin"));
  ExpectSameModel(model, from_text);
  ExpectSameModel(model, from_binary);
  // Binary -> text -> binary gives the same bytes.
  WriteColmapModelText(dir.Sub("txt2"), from_binary);
  WriteColmapModelBinary(dir.Sub("bin2"), ReadColmapModelText(dir.Sub("txt2")));
  for (const char* f : {"/cameras.bin", "/images.bin", "/points3D.bin"}) {
    EXPECT_EQ(ReadFileToString(dir.Sub("bin") + f), ReadFileToString(dir.Sub("bin2") + f)) << f;
  }
}

template <typename F>
void ExpectInputError(F&& parse, const std::string& needle) {
  try {
    parse();
    ADD_FAILURE() << "accepted malformed input; expected an error about " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ColmapModel, RejectsMalformedFiles) {
  ExpectInputError([] { ParseColmapCamerasText("1 PINHOLE 640 480 500 500 320\n", "c.txt"); }, "4 parameters");
  ExpectInputError([] { ParseColmapCamerasText("1 FANCY 640 480 1\n", "c.txt"); }, "unknown camera model");
  ExpectInputError([] { ParseColmapCamerasText("1 PINHOLE 640 480 a 1 2 3\n", "c.txt"); }, "c.txt:line 1");
  ExpectInputError([] { ParseColmapCamerasText("1 SIMPLE_PINHOLE 1 1 1 1 1\n1 SIMPLE_PINHOLE 1 1 1 1 1\n", "c.txt"); },
                   "duplicate");
  ExpectInputError([] { ParseColmapImagesText("1 1 0 0 0 0 0 0 1 a.png\n", "i.txt"); }, "missing POINTS2D");
  ExpectInputError([] { ParseColmapImagesText("1 1 0 0 0 0 0 0 1 a.png\n1 2\n", "i.txt"); }, "triples");
  ExpectInputError([] { ParseColmapImagesText("1 0 0 0 0 0 0 0 1 a.png\n\n", "i.txt"); }, "zero quaternion");
  ExpectInputError([] { ParseColmapPoints3DText("1 0 0 0 300 0 0 1\n", "p.txt"); }, "0..255");
  ExpectInputError([] { ParseColmapPoints3DText("1 0 0 0 1 2 3 1 5\n", "p.txt"); }, "fields");
  ExpectInputError([] { ParseColmapPoints3DText("1 0 0 0 1 2 3 1 2 -1\n", "p.txt"); }, "track element (2, -1)");
  // Binary twins of the text checks (tests/fuzz/corpus/colmap_binary/finding_*): a zero quaternion, a
  // track id of 2^32 - 1 (COLMAP's uint32; an int would read -1).
  std::string zero_q;
  auto put_zero_q = [&](const auto& v) { zero_q.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put_zero_q(uint64_t{1});
  put_zero_q(int32_t{1});
  for (double q : {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}) put_zero_q(q);
  put_zero_q(int32_t{1});
  zero_q += std::string("a.png") + '\0';
  put_zero_q(uint64_t{0});
  ExpectInputError([&] { ParseColmapImagesBinary(zero_q, "i.bin"); }, "zero quaternion");
  std::string point;
  auto put_point = [&](const auto& v) { point.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put_point(uint64_t{1});
  put_point(uint64_t{7});
  for (double x : {0.0, 0.0, 1.0}) put_point(x);
  for (uint8_t c : {uint8_t{1}, uint8_t{2}, uint8_t{3}}) put_point(c);
  put_point(0.5);
  put_point(uint64_t{1});
  put_point(uint32_t{0xFFFFFFFFu});
  put_point(uint32_t{0});
  ExpectInputError([&] { ParseColmapPoints3DBinary(point, "p.bin"); }, "track element (-1, 0)");
  // Binary: truncated record, a count larger than the file, trailing bytes, bad model id.
  std::string camera;
  auto put = [&](const auto& v) { camera.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put(uint64_t{1});
  put(int32_t{1});
  put(int32_t{0});
  put(uint64_t{4});
  put(uint64_t{3});
  for (double v : {1.0, 2.0, 2.0}) put(v);
  ASSERT_NO_THROW(ParseColmapCamerasBinary(camera, "c.bin"));
  ExpectInputError([&] { ParseColmapCamerasBinary(camera.substr(0, camera.size() - 1), "c.bin"); }, "file ends");
  ExpectInputError([&] { ParseColmapCamerasBinary(camera + "x", "c.bin"); }, "trailing");
  std::string huge = camera;
  huge[7] = '\x7f';
  ExpectInputError([&] { ParseColmapCamerasBinary(huge, "c.bin"); }, "exceeds");
  std::string bad_model = camera;
  bad_model[12] = 42;
  ExpectInputError([&] { ParseColmapCamerasBinary(bad_model, "c.bin"); }, "unknown camera model id");
  std::string image;
  auto put_image = [&](const auto& v) { image.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put_image(uint64_t{1});
  put_image(int32_t{1});
  for (int k = 0; k < 7; ++k) put_image(1.0);
  put_image(int32_t{1});
  image += "no terminator";
  ExpectInputError([&] { ParseColmapImagesBinary(image, "i.bin"); }, "");
  TempDir dir;
  ExpectInputError([&] { ReadColmapModel(dir.Sub("")); }, "no COLMAP model");
}

}  // namespace
}  // namespace rrr
