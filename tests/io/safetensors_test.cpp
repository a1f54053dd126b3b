// Tests of rrr/io/safetensors: round trip, exact half/bfloat16 conversion, and a clear
// InputError (never a crash or an over-read) for every kind of malformed file.
#include "rrr/io/safetensors.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "rrr/core/error.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

class SafetensorsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rrr_safetensors_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// A file from a header string and data bytes, with an explicit header length.
std::string MakeFile(const std::string& header, const std::string& data, uint64_t length) {
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((length >> (8 * i)) & 0xff);
  return out + header + data;
}
std::string MakeFile(const std::string& header, const std::string& data) {
  return MakeFile(header, data, header.size());
}

// Expects an InputError whose message contains every fragment.
void ExpectInputError(const std::string& bytes, const std::vector<std::string>& fragments) {
  try {
    SafetensorsReader::FromBytes(bytes, "bad.safetensors");
    FAIL() << "no error for a malformed file";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("bad.safetensors"), std::string::npos) << message;
    for (const auto& f : fragments) EXPECT_NE(message.find(f), std::string::npos) << message;
  }
}

TEST_F(SafetensorsTest, RoundTripKeepsValuesOrderShapesAndMetadata) {
  std::vector<float> a(2 * 3);
  for (size_t i = 0; i < a.size(); ++i) a[i] = 0.25f * static_cast<float>(i) - 1.0f;
  const std::vector<int64_t> ints = {-5, 7, 1LL << 40};
  const std::vector<uint16_t> halves = {0x3c00, 0xc000};  // 1.0, -2.0
  SafetensorsWriter writer;
  writer.AddFloat32("z.first", {2, 3}, a.data());
  writer.Add("a.second", "I64", {3}, ints.data(), ints.size() * 8);
  writer.Add("m.half", "F16", {2}, halves.data(), 4);
  writer.Add("empty", "F32", {0, 4}, nullptr, 0);
  writer.SetMetadata("format", "pt");
  writer.SetMetadata("note", "caf\xc3\xa9");
  writer.Write(Path("rt.safetensors"));

  SafetensorsReader reader(Path("rt.safetensors"));
  ASSERT_EQ(reader.tensors().size(), 4u);
  EXPECT_EQ(reader.tensors()[0].name, "z.first");  // header order = insertion order
  EXPECT_EQ(reader.tensors()[1].name, "a.second");
  EXPECT_EQ(reader.metadata().at("format"), "pt");
  EXPECT_EQ(reader.metadata().at("note"), "caf\xc3\xa9");
  EXPECT_EQ(reader.ReadFloat32("z.first"), a);
  EXPECT_EQ(reader.Find("z.first")->shape, (std::vector<int64_t>{2, 3}));
  const auto* info = reader.Find("a.second");
  ASSERT_NE(info, nullptr);
  std::vector<int64_t> back(3);
  std::memcpy(back.data(), reader.Data(*info), 24);
  EXPECT_EQ(back, ints);
  EXPECT_EQ(reader.ReadFloat32("m.half"), (std::vector<float>{1.0f, -2.0f}));
  EXPECT_TRUE(reader.ReadFloat32("empty").empty());
  EXPECT_EQ(reader.Find("nope"), nullptr);
  EXPECT_THROW(reader.ReadFloat32("nope"), InputError);
  EXPECT_THROW(reader.ReadFloat32("a.second"), InputError);  // integer tensor is not float

  // Header length is a multiple of 8, so the data area is aligned.
  std::ifstream in(Path("rt.safetensors"), std::ios::binary);
  uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), 8);
  EXPECT_EQ(n % 8, 0u);
}

TEST(SafetensorsConversion, HalfIsExactForEveryBitPattern) {
  // Reference: decode the half from its fields with ldexp (exact in double).
  for (uint32_t h = 0; h < 0x10000; ++h) {
    const int sign = (h >> 15) & 1, exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
    const float got = HalfToFloat(static_cast<uint16_t>(h));
    if (exponent == 0x1f) {
      if (mantissa == 0) {
        EXPECT_TRUE(std::isinf(got) && std::signbit(got) == (sign == 1)) << h;
      } else {
        EXPECT_TRUE(std::isnan(got)) << h;
      }
      continue;
    }
    const double magnitude = exponent == 0 ? std::ldexp(mantissa, -24) : std::ldexp(1024 + mantissa, exponent - 25);
    const double expected = sign ? -magnitude : magnitude;
    ASSERT_EQ(static_cast<double>(got), expected) << "half bits " << h;
    EXPECT_EQ(std::signbit(got), sign == 1) << h;
  }
}

TEST(SafetensorsConversion, BFloat16IsTheUpperHalfOfAFloat) {
  std::mt19937 rng(3);
  for (int i = 0; i < 10000; ++i) {
    const uint16_t b = static_cast<uint16_t>(rng());
    const uint32_t bits = static_cast<uint32_t>(b) << 16;
    float expected;
    std::memcpy(&expected, &bits, 4);
    const float got = BFloat16ToFloat(b);
    if (std::isnan(expected)) {
      EXPECT_TRUE(std::isnan(got));
    } else {
      EXPECT_EQ(got, expected);
    }
  }
  EXPECT_EQ(BFloat16ToFloat(0x3f80), 1.0f);
  EXPECT_EQ(BFloat16ToFloat(0xc040), -3.0f);
}

TEST(SafetensorsReader, ReadsBFloat16AndF64AsFloat) {
  const uint16_t bf[2] = {0x3f80, 0x4049};  // 1.0, 3.140625
  const double d[2] = {0.5, -1e-3};
  std::string data(reinterpret_cast<const char*>(bf), 4);
  data += std::string(reinterpret_cast<const char*>(d), 16);
  const std::string header = R"({"b":{"dtype":"BF16","shape":[2],"data_offsets":[0,4]},)"
                             R"("d":{"dtype":"F64","shape":[2],"data_offsets":[4,20]}})";
  const auto reader = SafetensorsReader::FromBytes(MakeFile(header, data), "mem");
  EXPECT_EQ(reader.ReadFloat32("b"), (std::vector<float>{1.0f, 3.140625f}));
  EXPECT_EQ(reader.ReadFloat32("d"), (std::vector<float>{0.5f, static_cast<float>(-1e-3)}));
}

TEST(SafetensorsReader, MissingFileNamesThePath) {
  try {
    SafetensorsReader reader("/nonexistent/dir/x.safetensors");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.safetensors"), std::string::npos);
  }
}

const std::string kGoodHeader = R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})";
const std::string kGoodData(8, '\0');

TEST(SafetensorsMalformed, TooShortForTheLength) {
  ExpectInputError("", {"header length"});
  ExpectInputError(std::string(5, '\0'), {"header length"});
}

TEST(SafetensorsMalformed, Truncated) {
  const std::string good = MakeFile(kGoodHeader, kGoodData);
  EXPECT_NO_THROW(SafetensorsReader::FromBytes(good, "good"));
  // Cut inside the data area: the tensor's range is now outside it.
  ExpectInputError(good.substr(0, good.size() - 3), {"tensor 't'", "outside"});
  // Cut inside the header.
  ExpectInputError(good.substr(0, 8 + kGoodHeader.size() / 2), {"past the end"});
}

TEST(SafetensorsMalformed, HeaderLengthPastTheEnd) {
  ExpectInputError(MakeFile(kGoodHeader, kGoodData, kGoodHeader.size() + kGoodData.size() + 1), {"past the end"});
}

TEST(SafetensorsMalformed, HugeHeaderLength) {
  ExpectInputError(MakeFile(kGoodHeader, kGoodData, 1ull << 62), {"cap"});
  ExpectInputError(MakeFile(kGoodHeader, kGoodData, ~0ull), {"cap"});
}

TEST(SafetensorsMalformed, NonJsonHeader) {
  ExpectInputError(MakeFile("this is not json at all!", kGoodData), {"JSON"});
  ExpectInputError(MakeFile(R"({"t":{"dtype":"F32",)", kGoodData), {"JSON"});
  ExpectInputError(MakeFile("[1,2,3]", ""), {"not a JSON object"});
  ExpectInputError(MakeFile("{\"\xff\xfe\":1}", ""), {"JSON"});  // invalid UTF-8
}

TEST(SafetensorsMalformed, OverlappingOffsets) {
  const std::string header = R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                             R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})";
  ExpectInputError(MakeFile(header, std::string(12, '\0')), {"overlaps"});
}

TEST(SafetensorsMalformed, OutOfRangeOffsets) {
  const std::string header = R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[8,16]}})";
  ExpectInputError(MakeFile(header, std::string(12, '\0')), {"tensor 'a'", "outside"});
  const std::string reversed = R"({"a":{"dtype":"F32","shape":[0],"data_offsets":[8,4]}})";
  ExpectInputError(MakeFile(reversed, std::string(12, '\0')), {"tensor 'a'"});
  const std::string huge = R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[18446744073709551615,7]}})";
  ExpectInputError(MakeFile(huge, std::string(12, '\0')), {"tensor 'a'"});
}

TEST(SafetensorsMalformed, UnknownDtype) {
  const std::string header = R"({"a":{"dtype":"F24","shape":[2],"data_offsets":[0,8]}})";
  ExpectInputError(MakeFile(header, kGoodData), {"tensor 'a'", "unknown dtype", "F24"});
}

TEST(SafetensorsMalformed, SizeMismatch) {
  const std::string header = R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})";
  ExpectInputError(MakeFile(header, kGoodData), {"tensor 'a'", "does not match"});
  // Element count overflowing 64 bits must not wrap around to a matching size.
  const std::string overflow = R"({"a":{"dtype":"F32","shape":[4294967296,4294967296,2],"data_offsets":[0,8]}})";
  ExpectInputError(MakeFile(overflow, kGoodData), {"tensor 'a'", "does not match"});
}

TEST(SafetensorsMalformed, BadFields) {
  ExpectInputError(MakeFile(R"({"a":{"dtype":"F32","shape":[2.5],"data_offsets":[0,8]}})", kGoodData),
                   {"tensor 'a' shape", "integer"});
  ExpectInputError(MakeFile(R"({"a":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", kGoodData),
                   {"tensor 'a' shape"});
  ExpectInputError(MakeFile(R"({"a":{"dtype":"F32","shape":[2]}})", kGoodData), {"tensor 'a' data_offsets"});
  ExpectInputError(MakeFile(R"({"a":{"shape":[2],"data_offsets":[0,8]}})", kGoodData), {"tensor 'a' dtype"});
  ExpectInputError(MakeFile(R"({"a":[1,2]})", kGoodData), {"tensor 'a'"});
  ExpectInputError(MakeFile(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8],"x":1}})", kGoodData),
                   {"tensor 'a'", "unknown field"});
  ExpectInputError(MakeFile(R"({"__metadata__":{"k":3}})", ""), {"__metadata__.k", "string"});
  ExpectInputError(MakeFile(R"({"__metadata__":[1]})", ""), {"__metadata__"});
  ExpectInputError(MakeFile(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                            R"("a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})",
                            kGoodData),
                   {"duplicate", "'a'"});
}

TEST(SafetensorsMalformed, RandomCorruptionNeverCrashes) {
  // Flip bytes of a valid file; every outcome is either a valid reader or an InputError.
  SafetensorsWriter writer;
  std::vector<float> v(16, 1.5f);
  writer.AddFloat32("w", {4, 4}, v.data());
  writer.AddFloat32("b", {4}, v.data());
  writer.SetMetadata("k", "v");
  const std::string path = (fs::temp_directory_path() / ("rrr_st_corrupt_" + std::to_string(::getpid()))).string();
  writer.Write(path);
  std::ifstream in(path, std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(path);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string bytes = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = static_cast<char>(rng());
    if (rng() % 4 == 0) bytes.resize(rng() % bytes.size());
    try {
      const auto reader = SafetensorsReader::FromBytes(bytes, "fuzz");
      for (const auto& t : reader.tensors()) {
        if (t.dtype == "F32" || t.dtype == "F16" || t.dtype == "BF16" || t.dtype == "F64") {
          reader.ReadFloat32(t.name);
        }
      }
    } catch (const InputError&) {
    }
  }
}

}  // namespace
}  // namespace rrr
