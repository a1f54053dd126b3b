// Tests of rrr/io/npy and rrr/io/npz: round trips, the exact bytes numpy writes (headers
// built here by hand from the NPY format specification), and malformed files.
#include <gtest/gtest.h>
#include <zip.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

// The .npy bytes numpy 1.23+ writes: magic, version 1.0, little-endian uint16 header length,
// the dict with sorted keys, growth-axis padding (21 - digits of shape[0]), spaces to make
// the total prefix a multiple of 64, a newline, then the payload.
std::string NumpyV1Bytes(const std::string& dict, int64_t growth_dim, bool has_shape, const std::string& payload) {
  std::string header = dict;
  if (has_shape) header.append(21 - std::to_string(growth_dim).size(), ' ');
  const size_t unpadded = 10 + header.size() + 1;
  header.append(64 - unpadded % 64, ' ');
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  return bytes + header + payload;
}

TEST(Npy, SerializeMatchesNumpyBytesFloat32Matrix) {
  const float values[6] = {0.f, 1.5f, -2.f, 3.25f, 1e-3f, 7.f};
  const NpyArray array = MakeNpyFloat32({2, 3}, values);
  const std::string payload(reinterpret_cast<const char*>(values), sizeof(values));
  const std::string expected =
      NumpyV1Bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", 2, true, payload);
  EXPECT_EQ(SerializeNpy(array), expected);
  EXPECT_EQ(expected.size() % 64, sizeof(values) % 64);  // header prefix is 64-aligned
  EXPECT_EQ(expected.size(), 128u + sizeof(values));     // numpy's header for this array is 128 bytes
}

TEST(Npy, SerializeMatchesNumpyBytesVectorAndScalar) {
  const double v[3] = {1.0, 2.0, 3.0};
  EXPECT_EQ(SerializeNpy(MakeNpyFloat64({3}, v)),
            NumpyV1Bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }", 3, true,
                         std::string(reinterpret_cast<const char*>(v), sizeof(v))));
  const double s = 4.5;
  EXPECT_EQ(SerializeNpy(MakeNpyFloat64({}, &s)),
            NumpyV1Bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (), }", 0, false,
                         std::string(reinterpret_cast<const char*>(&s), sizeof(s))));
}

TEST(Npy, ParsesNumpyBytesOfEveryDtype) {
  // uint16 depth PNG-like values, as numpy writes '<u2'.
  const uint16_t u16[4] = {0, 1, 65535, 5000};
  NpyArray a = ParseNpy(NumpyV1Bytes("{'descr': '<u2', 'fortran_order': False, 'shape': (2, 2), }", 2, true,
                                     std::string(reinterpret_cast<const char*>(u16), sizeof(u16))),
                        "u16.npy");
  EXPECT_EQ(a.dtype, "<u2");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 2}));
  EXPECT_EQ(a.ToFloat64(), (std::vector<double>{0, 1, 65535, 5000}));
  const int64_t i64[2] = {-7, 1LL << 40};
  a = ParseNpy(NumpyV1Bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (2,), }", 2, true,
                            std::string(reinterpret_cast<const char*>(i64), sizeof(i64))),
               "i64.npy");
  EXPECT_EQ(a.ToFloat64(), (std::vector<double>{-7.0, 1099511627776.0}));
  a = ParseNpy(NumpyV1Bytes("{'descr': '|b1', 'fortran_order': False, 'shape': (3,), }", 3, true,
                            std::string("\x01\x00\x01", 3)),
               "b.npy");
  EXPECT_EQ(a.ToFloat32(), (std::vector<float>{1.f, 0.f, 1.f}));
  // float16: 1.0 = 0x3c00, -2.0 = 0xc000, smallest subnormal 0x0001 = 2^-24, inf 0x7c00.
  const uint16_t f16[4] = {0x3c00, 0xc000, 0x0001, 0x7c00};
  a = ParseNpy(NumpyV1Bytes("{'descr': '<f2', 'fortran_order': False, 'shape': (4,), }", 4, true,
                            std::string(reinterpret_cast<const char*>(f16), sizeof(f16))),
               "f16.npy");
  const std::vector<float> f = a.ToFloat32();
  EXPECT_EQ(f[0], 1.f);
  EXPECT_EQ(f[1], -2.f);
  EXPECT_EQ(f[2], std::ldexp(1.f, -24));
  EXPECT_TRUE(std::isinf(f[3]));
  // Fortran order and older (16-byte aligned, no growth padding) headers are read too.
  const float ff[2] = {1.f, 2.f};
  std::string header = "{'descr': '<f4', 'fortran_order': True, 'shape': (1, 2), }";
  header.append(16 - (10 + header.size() + 1) % 16, ' ');
  header += '\n';
  std::string old = std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(header.size()) + '\0' + header +
                    std::string(reinterpret_cast<const char*>(ff), sizeof(ff));
  a = ParseNpy(old, "old.npy");
  EXPECT_TRUE(a.fortran_order);
  EXPECT_EQ(a.ToFloat32(), (std::vector<float>{1.f, 2.f}));
}

TEST(Npy, ReserializesRealNumpyFileByteForByte) {
  // tests/data/depth_eval/gt/000000.npy was written by numpy (np.save of a float32 40x56 map).
  const std::string path = std::string(RRR_TEST_DATA_DIR) + "/depth_eval/gt/000000.npy";
  const std::string bytes = ReadFileToString(path);
  const NpyArray array = ParseNpy(bytes, path);
  EXPECT_EQ(array.dtype, "<f4");
  EXPECT_EQ(array.shape, (std::vector<int64_t>{40, 56}));
  EXPECT_EQ(SerializeNpy(array), bytes);
}

TEST(Npy, ParsesVersion2And3Headers) {
  const float v[1] = {42.f};
  for (int major : {2, 3}) {
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }";
    header.append(64 - (12 + header.size() + 1) % 64, ' ');
    header += '\n';
    std::string bytes = std::string("\x93NUMPY", 6) + static_cast<char>(major) + '\0';
    const uint32_t len = static_cast<uint32_t>(header.size());
    bytes.append(reinterpret_cast<const char*>(&len), 4);
    bytes += header + std::string(reinterpret_cast<const char*>(v), 4);
    EXPECT_EQ(ParseNpy(bytes, "v.npy").ToFloat32(), (std::vector<float>{42.f}));
  }
}

TEST(Npy, LargeHeaderUsesVersion2) {
  NpyArray array;
  array.dtype = "|u1";
  array.shape.assign(25000, 1);  // a 25000-d shape needs a header over 65535 bytes
  array.data.assign(1, 9);
  const std::string bytes = SerializeNpy(array);
  EXPECT_EQ(bytes[6], '\x02');
  const NpyArray back = ParseNpy(bytes, "big.npy");
  EXPECT_EQ(back.shape.size(), 25000u);
  EXPECT_EQ(back.data, array.data);
}

TEST(Npy, FileRoundTrip) {
  TempDir dir;
  std::vector<float> values(5 * 7);
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.1f * static_cast<float>(i) - 1.f;
  WriteNpy(dir.Sub("a.npy"), MakeNpyFloat32({5, 7}, values.data()));
  const NpyArray back = ReadNpy(dir.Sub("a.npy"));
  EXPECT_EQ(back.dtype, "<f4");
  EXPECT_EQ(back.shape, (std::vector<int64_t>{5, 7}));
  EXPECT_FALSE(back.fortran_order);
  EXPECT_EQ(back.ToFloat32(), values);
  EXPECT_EQ(back.NumElements(), 35);
}

// Expects ParseNpy to throw an InputError whose message names the file and contains `needle`.
void ExpectRejected(const std::string& bytes, const std::string& needle) {
  try {
    ParseNpy(bytes, "bad.npy");
    ADD_FAILURE() << "accepted a malformed file; expected an error about " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.npy"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Npy, RejectsMalformedFiles) {
  const float v[6] = {};
  const std::string payload(reinterpret_cast<const char*>(v), sizeof(v));
  const std::string good =
      NumpyV1Bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", 2, true, payload);
  ASSERT_NO_THROW(ParseNpy(good, "good.npy"));
  ExpectRejected("", "not a .npy file");
  ExpectRejected("PK\x03\x04 not npy at all", "not a .npy file");
  std::string bad_version = good;
  bad_version[6] = 4;
  ExpectRejected(bad_version, "version");
  std::string long_header = good;
  long_header[8] = '\xff';
  long_header[9] = '\xff';
  ExpectRejected(long_header, "past the end");
  ExpectRejected(good.substr(0, 9), "header length");
  ExpectRejected(good.substr(0, good.size() - 1), "needs 24 bytes");
  ExpectRejected(good + "x", "needs 24 bytes");
  ExpectRejected(NumpyV1Bytes("{'descr': '>f4', 'fortran_order': False, 'shape': (2, 3), }", 2, true, payload),
                 "big-endian");
  ExpectRejected(NumpyV1Bytes("{'descr': '|O', 'fortran_order': False, 'shape': (2, 3), }", 2, true, payload),
                 "object");
  ExpectRejected(NumpyV1Bytes("{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (6,), }", 6, true, payload),
                 "structured");
  ExpectRejected(NumpyV1Bytes("{'descr': '<U4', 'fortran_order': False, 'shape': (2, 3), }", 2, true, payload),
                 "unsupported dtype");
  ExpectRejected(NumpyV1Bytes("{'descr': '<f4', 'shape': (2, 3), }", 2, true, payload), "lacks a key");
  ExpectRejected(NumpyV1Bytes("{'descr': '<f4', 'fortran_order': 0, 'shape': (2, 3), }", 2, true, payload),
                 "not a bool");
  ExpectRejected(NumpyV1Bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, -3), }", 2, true, payload),
                 "non-integer");
  ExpectRejected(NumpyV1Bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), 'x': 1}", 2, true, payload),
                 "unexpected header key");
  ExpectRejected(NumpyV1Bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999, 99999999999, "
                              "99999999999), }",
                              2, true, payload),
                 "overflows");
  ExpectRejected(NumpyV1Bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3) ", 2, true, payload),
                 "npy header");
}

TEST(Npy, ToFloatRejectsNonNumeric) {
  NpyArray array;
  array.dtype = "<c8";
  array.shape = {1};
  array.data.assign(8, 0);
  EXPECT_THROW(array.ToFloat32(), InputError);
}

TEST(Npz, RoundTripStoredAndCompressed) {
  TempDir dir;
  const double pose[16] = {1, 0, 0, 0.5, 0, 1, 0, -0.25, 0, 0, 1, 2, 0, 0, 0, 1};
  const float intrinsics[9] = {500, 0, 320, 0, 510, 240, 0, 0, 1};
  std::map<std::string, NpyArray> arrays{{"pose", MakeNpyFloat64({4, 4}, pose)},
                                         {"intrinsics", MakeNpyFloat32({3, 3}, intrinsics)}};
  for (bool compressed : {false, true}) {
    const std::string path = dir.Sub(compressed ? "c.npz" : "s.npz");
    WriteNpz(path, arrays, compressed);
    const auto back = ReadNpz(path);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back.at("pose").shape, (std::vector<int64_t>{4, 4}));
    EXPECT_EQ(back.at("pose").ToFloat64(), std::vector<double>(pose, pose + 16));
    EXPECT_EQ(back.at("intrinsics").dtype, "<f4");
    EXPECT_EQ(back.at("intrinsics").ToFloat32(), std::vector<float>(intrinsics, intrinsics + 9));
    // The members are real zip entries named <key>.npy with the requested method, as
    // numpy.savez / savez_compressed write them; checked through libzip directly.
    int err = 0;
    zip_t* z = zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &err);
    ASSERT_NE(z, nullptr);
    zip_stat_t st;
    ASSERT_EQ(zip_stat(z, "pose.npy", 0, &st), 0);
    EXPECT_EQ(st.comp_method, compressed ? ZIP_CM_DEFLATE : ZIP_CM_STORE);
    EXPECT_EQ(st.size, SerializeNpy(arrays.at("pose")).size());
    zip_discard(z);
  }
}

TEST(Npz, RejectsCorruptArchives) {
  TempDir dir;
  const float v[4] = {1, 2, 3, 4};
  const std::string path = dir.Sub("a.npz");
  WriteNpz(path, {{"depth", MakeNpyFloat32({2, 2}, v)}}, true);
  std::string bytes = ReadFileToString(path);
  auto expect_input_error = [&](const std::string& contents, const std::string& name) {
    const std::string p = dir.Sub(name);
    WriteFileAtomic(p, contents);
    try {
      ReadNpz(p);
      ADD_FAILURE() << "accepted corrupt archive " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  };
  expect_input_error("not a zip file", "text.npz");
  expect_input_error(bytes.substr(0, bytes.size() / 2), "truncated.npz");
  std::string flipped = bytes;
  flipped[40] ^= 0x5a;  // inside the deflated data of the only member
  expect_input_error(flipped, "flipped.npz");
  // A zip whose member is not a .npy file.
  {
    zip_error_t error;
    zip_error_init(&error);
    const std::string p = dir.Sub("other.npz");
    int err = 0;
    zip_t* z = zip_open(p.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    ASSERT_NE(z, nullptr);
    static const char kText[] = "hello";
    zip_source_t* s = zip_source_buffer(z, kText, 5, 0);
    ASSERT_GE(zip_file_add(z, "readme.txt", s, 0), 0);
    ASSERT_EQ(zip_close(z), 0);
    EXPECT_THROW(ReadNpz(p), InputError);
  }
  EXPECT_THROW(ReadNpz(dir.Sub("missing.npz")), InputError);
}

}  // namespace
}  // namespace rrr
