// Tests of rrr/io/ply: round trips (float and double, colours, confidences, streaming),
// the exact header written, reading a real Open3D-written file, and malformed files.
#include "rrr/io/ply.h"

#include <gtest/gtest.h>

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

PointCloud SampleCloud() {
  PointCloud cloud;
  cloud.points = {{0.5, -1.25, 3.0}, {1e-3, 2.0, -7.5}, {100.0, 0.0, 0.25}};
  cloud.colors = {{{255, 0, 10}}, {{1, 2, 3}}, {{128, 64, 32}}};
  cloud.confidence = {0.5f, 1.5f, 20.0f};
  return cloud;
}

TEST(Ply, RoundTripWithColorsAndConfidence) {
  TempDir dir;
  const PointCloud cloud = SampleCloud();
  WritePly(dir.Sub("a.ply"), cloud);
  const std::string bytes = ReadFileToString(dir.Sub("a.ply"));
  const std::string expected_header =
      "ply\nformat binary_little_endian 1.0\ncomment written by rrr\nelement vertex 000000000003\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float confidence\nend_header\n";
  ASSERT_EQ(bytes.substr(0, expected_header.size()), expected_header);
  EXPECT_EQ(bytes.size(), expected_header.size() + 3 * (12 + 3 + 4));
  const PointCloud back = ReadPly(dir.Sub("a.ply"));
  ASSERT_EQ(back.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(back.points[i][k], static_cast<double>(static_cast<float>(cloud.points[i][k])));
    EXPECT_EQ(back.colors[i], cloud.colors[i]);
    EXPECT_EQ(back.confidence[i], cloud.confidence[i]);
  }
}

TEST(Ply, DoublePrecisionAndPlainPoints) {
  TempDir dir;
  PointCloud cloud;
  cloud.points = {{0.1, 0.2, 0.3}, {1.0 / 3.0, -2.0 / 7.0, 1e10}};
  PlyWriteOptions options;
  options.double_precision = true;
  WritePly(dir.Sub("d.ply"), cloud, options);
  const PointCloud back = ReadPly(dir.Sub("d.ply"));
  EXPECT_EQ(back.points, cloud.points);
  EXPECT_TRUE(back.colors.empty());
  EXPECT_TRUE(back.confidence.empty());
}

TEST(Ply, StreamWriterPatchesCountAndIsAtomic) {
  TempDir dir;
  {
    PlyStreamWriter writer(dir.Sub("s.ply"), true, false);
    for (int i = 0; i < 1000; ++i) writer.Add(Eigen::Vector3d(i, 2 * i, -i), {static_cast<uint8_t>(i % 256), 0, 7});
    EXPECT_FALSE(fs::exists(dir.Sub("s.ply")));  // nothing at the path until Finish
    writer.Finish();
  }
  const PointCloud back = ReadPly(dir.Sub("s.ply"));
  ASSERT_EQ(back.size(), 1000u);
  EXPECT_EQ(back.points[999], Eigen::Vector3d(999, 1998, -999));
  EXPECT_EQ(back.colors[300], (std::array<uint8_t, 3>{44, 0, 7}));
  {
    PlyStreamWriter abandoned(dir.Sub("t.ply"), false, false);
    abandoned.Add(Eigen::Vector3d(1, 2, 3));
  }
  EXPECT_FALSE(fs::exists(dir.Sub("t.ply")));
}

TEST(Ply, ReadsOpen3dWrittenFile) {
  // tests/data/pointmap/example_gt.ply was written by Open3D 0.16.1: double x, y, z.
  const PointCloud cloud = ReadPly(std::string(RRR_TEST_DATA_DIR) + "/pointmap/example_gt.ply");
  EXPECT_EQ(cloud.size(), 5000u);
  EXPECT_TRUE(cloud.colors.empty());
  for (const auto& p : cloud.points) ASSERT_TRUE(p.allFinite());
}

TEST(Ply, SkipsOtherPropertiesAndLaterElements) {
  std::string header =
      "ply\r\nformat binary_little_endian 1.0\r\ncomment x\r\nelement camera 1\r\nproperty int id\r\n"
      "element vertex 2\r\nproperty uchar flag\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
      "property float nx\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n";
  std::string data;
  const int32_t id = 7;
  data.append(reinterpret_cast<const char*>(&id), 4);
  for (int v = 0; v < 2; ++v) {
    data += static_cast<char>(1);
    const double xyz[3] = {v + 0.5, -1.0, 2.0};
    data.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    const float nx = 0.f;
    data.append(reinterpret_cast<const char*>(&nx), 4);
  }
  data += "\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00";
  const PointCloud cloud = ParsePly(header + data, "mixed.ply");
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.points[1], Eigen::Vector3d(1.5, -1.0, 2.0));
}

void ExpectRejected(const std::string& bytes, const std::string& needle) {
  try {
    ParsePly(bytes, "bad.ply");
    ADD_FAILURE() << "accepted a malformed PLY; expected an error about " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.ply"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Ply, RejectsMalformedFiles) {
  const std::string good_header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  const std::string data(24, '\0');
  ASSERT_NO_THROW(ParsePly(good_header + data, "good.ply"));
  ExpectRejected("", "not a PLY file");
  ExpectRejected("PK\x03\x04", "not a PLY file");
  ExpectRejected("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nend_header\n", "ascii");
  ExpectRejected("ply\nformat binary_big_endian 1.0\nelement vertex 0\nend_header\n", "binary_big_endian");
  ExpectRejected(good_header + data.substr(0, 23), "vertices");
  ExpectRejected("ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n", "end_header");
  ExpectRejected("ply\nformat binary_little_endian 1.0\nelement vertex -2\nend_header\n", "element count");
  ExpectRejected(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty int x\nproperty float y\n"
      "property float z\nend_header\n" +
          std::string(12, '\0'),
      "not float or double");
  ExpectRejected(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "end_header\n" +
          std::string(8, '\0'),
      "missing x, y or z");
  ExpectRejected(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
      "end_header\n",
      "duplicate");
  ExpectRejected("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty half x\nend_header\n",
                 "unknown property type");
  ExpectRejected(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty list uchar int x\n"
      "end_header\n",
      "list property");
  ExpectRejected(
      "ply\nformat binary_little_endian 1.0\nelement vertex 99999999999999999\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n",
      "vertices");
  ExpectRejected("ply\nformat binary_little_endian 1.0\nbogus line\nend_header\n", "unknown header keyword");
}

}  // namespace
}  // namespace rrr
