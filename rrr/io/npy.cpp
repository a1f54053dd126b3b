// rrr/io/npy: see npy.h. The header layout follows numpy/lib/format.py.
#include "rrr/io/npy.h"

#include <cctype>
#include <cstring>
#include <limits>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr size_t kArrayAlign = 64;           // numpy.lib.format.ARRAY_ALIGN
constexpr size_t kGrowthAxisMaxDigits = 21;  // numpy.lib.format.GROWTH_AXIS_MAX_DIGITS

enum class Kind { kFloat, kSigned, kUnsigned, kBool };

struct DtypeInfo {
  Kind kind;
  int64_t item_size;
};

// Decodes a numpy descr string such as "<f4". `source` names the file for errors.
DtypeInfo ParseDtype(const std::string& descr, const std::string& source) {
  const std::string expected = "a little-endian numeric or bool dtype such as '<f4', '<f8', '|u1', '<i8', '|b1'";
  if (descr.size() >= 2 && descr[1] == 'O') {
    throw InputError(source, "header 'descr'", "object arrays are not supported", expected);
  }
  if (descr.size() < 3) throw InputError(source, "header 'descr'", "unsupported dtype '" + descr + "'", expected);
  const char order = descr[0];
  const char kind_char = descr[1];
  int64_t size = 0;
  for (size_t i = 2; i < descr.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(descr[i])) || size > 64) {
      throw InputError(source, "header 'descr'", "unsupported dtype '" + descr + "'", expected);
    }
    size = size * 10 + (descr[i] - '0');
  }
  if (order == '>' && size > 1) {
    throw InputError(source, "header 'descr'", "big-endian dtype '" + descr + "' is not supported",
                     "little-endian ('<')");
  }
  if (order != '<' && order != '|' && order != '>') {
    throw InputError(source, "header 'descr'", "unsupported byte order in dtype '" + descr + "'", expected);
  }
  Kind kind;
  bool size_ok = false;
  switch (kind_char) {
    case 'f':
      kind = Kind::kFloat;
      size_ok = size == 2 || size == 4 || size == 8;
      break;
    case 'i':
      kind = Kind::kSigned;
      size_ok = size == 1 || size == 2 || size == 4 || size == 8;
      break;
    case 'u':
      kind = Kind::kUnsigned;
      size_ok = size == 1 || size == 2 || size == 4 || size == 8;
      break;
    case 'b':
      kind = Kind::kBool;
      size_ok = size == 1;
      break;
    default: throw InputError(source, "header 'descr'", "unsupported dtype '" + descr + "'", expected);
  }
  if (!size_ok) throw InputError(source, "header 'descr'", "unsupported dtype '" + descr + "'", expected);
  return {kind, size};
}

// IEEE half -> float, exact for every half value (subnormals, inf, nan included).
float HalfToFloat(uint16_t h) {
  const uint32_t sign = (h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1f;
  const uint32_t mantissa = h & 0x3ff;
  uint32_t bits;
  if (exponent == 0) {
    if (mantissa == 0) {
      bits = sign;
    } else {  // subnormal: value = mantissa * 2^-24, exactly representable as float
      float value = static_cast<float>(mantissa) * 5.9604644775390625e-8f;
      return sign ? -value : value;
    }
  } else if (exponent == 0x1f) {
    bits = sign | 0x7f800000u | (mantissa << 13);
  } else {
    bits = sign | ((exponent + 112) << 23) | (mantissa << 13);
  }
  float value;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

template <typename T>
T LoadLittleEndian(const uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));  // the supported targets are little-endian
  return value;
}

template <typename Out>
std::vector<Out> ConvertElements(const NpyArray& array) {
  const DtypeInfo info = ParseDtype(array.dtype, "npy array");
  const int64_t n = array.NumElements();
  RRR_CHECK(static_cast<int64_t>(array.data.size()) == n * info.item_size)
      << "npy data holds " << array.data.size() << " bytes for " << n << " elements of " << array.dtype;
  std::vector<Out> out(static_cast<size_t>(n));
  const uint8_t* p = array.data.data();
  for (int64_t i = 0; i < n; ++i, p += info.item_size) {
    double v = 0;
    switch (info.kind) {
      case Kind::kFloat:
        if (info.item_size == 2) out[i] = static_cast<Out>(HalfToFloat(LoadLittleEndian<uint16_t>(p)));
        else if (info.item_size == 4) out[i] = static_cast<Out>(LoadLittleEndian<float>(p));
        else out[i] = static_cast<Out>(LoadLittleEndian<double>(p));
        continue;
      case Kind::kSigned:
        if (info.item_size == 1) v = static_cast<double>(LoadLittleEndian<int8_t>(p));
        else if (info.item_size == 2) v = static_cast<double>(LoadLittleEndian<int16_t>(p));
        else if (info.item_size == 4) v = static_cast<double>(LoadLittleEndian<int32_t>(p));
        else v = static_cast<double>(LoadLittleEndian<int64_t>(p));
        break;
      case Kind::kUnsigned:
        if (info.item_size == 1) v = static_cast<double>(LoadLittleEndian<uint8_t>(p));
        else if (info.item_size == 2) v = static_cast<double>(LoadLittleEndian<uint16_t>(p));
        else if (info.item_size == 4) v = static_cast<double>(LoadLittleEndian<uint32_t>(p));
        else v = static_cast<double>(LoadLittleEndian<uint64_t>(p));
        break;
      case Kind::kBool: v = *p != 0 ? 1.0 : 0.0; break;
    }
    out[i] = static_cast<Out>(v);
  }
  return out;
}

// Multiplies with an overflow check; false when the product exceeds int64.
bool CheckedMultiply(int64_t a, int64_t b, int64_t* out) {
  if (a != 0 && b > std::numeric_limits<int64_t>::max() / a) return false;
  *out = a * b;
  return true;
}

// A minimal reader of the Python literal numpy writes as the header:
//   {'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }
class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  void Parse(NpyArray* array) {
    bool have_descr = false, have_order = false, have_shape = false;
    SkipSpace();
    Expect('{');
    while (true) {
      SkipSpace();
      if (Peek() == '}') break;
      const std::string key = ParseString();
      SkipSpace();
      Expect(':');
      SkipSpace();
      if (key == "descr") {
        if (have_descr) Fail("duplicate key 'descr'", "each key once");
        if (Peek() != '\'' && Peek() != '"') {
          Fail("'descr' is not a string (structured dtypes are not supported)", "a dtype string such as '<f4'");
        }
        array->dtype = ParseString();
        have_descr = true;
      } else if (key == "fortran_order") {
        if (have_order) Fail("duplicate key 'fortran_order'", "each key once");
        array->fortran_order = ParseBool();
        have_order = true;
      } else if (key == "shape") {
        if (have_shape) Fail("duplicate key 'shape'", "each key once");
        array->shape = ParseShape();
        have_shape = true;
      } else {
        Fail("unexpected header key '" + key + "'", "only 'descr', 'fortran_order' and 'shape'");
      }
      SkipSpace();
      if (Peek() == ',') {
        ++pos_;
        continue;
      }
      SkipSpace();
      if (Peek() != '}') Fail("malformed header dictionary", "',' or '}'");
    }
    Expect('}');
    SkipSpace();
    if (pos_ != text_.size()) Fail("trailing characters after the header dictionary", "spaces and a newline");
    if (!have_descr || !have_order || !have_shape) {
      Fail("header dictionary lacks a key", "'descr', 'fortran_order' and 'shape'");
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& problem, const std::string& expected) {
    throw InputError(source_, "npy header", problem, expected);
  }
  char Peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void SkipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n')) ++pos_;
  }
  void Expect(char c) {
    if (Peek() != c)
      Fail(std::string("malformed header dictionary at offset ") + std::to_string(pos_), std::string("'") + c + "'");
    ++pos_;
  }
  std::string ParseString() {
    const char quote = Peek();
    if (quote != '\'' && quote != '"') Fail("malformed header dictionary: expected a quoted string", "a string");
    ++pos_;
    const size_t end = text_.find(quote, pos_);
    if (end == std::string::npos) Fail("unterminated string in header", "a closing quote");
    std::string value = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return value;
  }
  bool ParseBool() {
    if (text_.compare(pos_, 4, "True") == 0) {
      pos_ += 4;
      return true;
    }
    if (text_.compare(pos_, 5, "False") == 0) {
      pos_ += 5;
      return false;
    }
    Fail("'fortran_order' is not a bool", "True or False");
  }
  std::vector<int64_t> ParseShape() {
    std::vector<int64_t> shape;
    Expect('(');
    while (true) {
      SkipSpace();
      if (Peek() == ')') break;
      if (!std::isdigit(static_cast<unsigned char>(Peek())))
        Fail("'shape' holds a non-integer", "a tuple of non-negative integers");
      int64_t value = 0;
      while (std::isdigit(static_cast<unsigned char>(Peek()))) {
        if (!CheckedMultiply(value, 10, &value) || value > std::numeric_limits<int64_t>::max() - 9) {
          Fail("'shape' dimension too large", "a dimension below 2^63");
        }
        value += text_[pos_++] - '0';
      }
      if (Peek() == 'L') ++pos_;  // Python 2 long literal
      shape.push_back(value);
      SkipSpace();
      if (Peek() == ',') {
        ++pos_;
        continue;
      }
      SkipSpace();
      if (Peek() != ')') Fail("malformed 'shape' tuple", "',' or ')'");
    }
    Expect(')');
    return shape;
  }

  const std::string& text_;
  const std::string& source_;
  size_t pos_ = 0;
};

std::string ShapeRepr(const std::vector<int64_t>& shape) {
  // Python's tuple repr: (), (3,), (2, 3)
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

template <typename T>
NpyArray MakeNpy(const std::vector<int64_t>& shape, const T* values, const char* dtype) {
  NpyArray array;
  array.dtype = dtype;
  array.shape = shape;
  const int64_t n = array.NumElements();
  array.data.resize(static_cast<size_t>(n) * sizeof(T));
  if (n > 0) {
    RRR_CHECK(values != nullptr) << "null values for a non-empty npy array";
    std::memcpy(array.data.data(), values, array.data.size());
  }
  return array;
}

}  // namespace

int64_t NpyArray::NumElements() const {
  int64_t n = 1;
  for (int64_t d : shape) {
    RRR_CHECK(d >= 0) << "negative npy dimension " << d;
    RRR_CHECK(CheckedMultiply(n, d, &n)) << "npy element count overflows";
  }
  return n;
}

int64_t NpyArray::ItemSize() const { return ParseDtype(dtype, "npy array").item_size; }

std::vector<float> NpyArray::ToFloat32() const { return ConvertElements<float>(*this); }
std::vector<double> NpyArray::ToFloat64() const { return ConvertElements<double>(*this); }

NpyArray MakeNpyFloat32(const std::vector<int64_t>& shape, const float* values) {
  return MakeNpy(shape, values, "<f4");
}
NpyArray MakeNpyFloat64(const std::vector<int64_t>& shape, const double* values) {
  return MakeNpy(shape, values, "<f8");
}

NpyArray ParseNpy(const std::string& bytes, const std::string& source) {
  if (bytes.size() < kMagicSize + 2 || std::memcmp(bytes.data(), kMagic, kMagicSize) != 0) {
    throw InputError(source, "magic", "not a .npy file", "the bytes \\x93NUMPY at offset 0");
  }
  const int major = static_cast<uint8_t>(bytes[6]);
  const int minor = static_cast<uint8_t>(bytes[7]);
  if ((major != 1 && major != 2 && major != 3) || minor != 0) {
    throw InputError(source, "version",
                     "unsupported .npy version " + std::to_string(major) + "." + std::to_string(minor),
                     "1.0, 2.0 or 3.0");
  }
  const size_t length_size = major == 1 ? 2 : 4;
  const size_t prefix = kMagicSize + 2 + length_size;
  if (bytes.size() < prefix)
    throw InputError(source, "header length", "file ends inside the header length", "a complete header");
  uint64_t header_length = 0;
  for (size_t i = 0; i < length_size; ++i) {
    header_length |= static_cast<uint64_t>(static_cast<uint8_t>(bytes[8 + i])) << (8 * i);
  }
  if (header_length > bytes.size() - prefix) {
    throw InputError(source, "header length",
                     "header length " + std::to_string(header_length) + " runs past the end of the file (" +
                         std::to_string(bytes.size()) + " bytes)",
                     "a header inside the file");
  }
  const std::string header = bytes.substr(prefix, header_length);
  for (unsigned char c : header) {
    // Versions 1 and 2 are latin-1 but numpy only writes ASCII; a NUL or control byte means corruption.
    if (c == 0 || (c < 0x20 && c != '\n' && c != '\t') || (major < 3 && c >= 0x80)) {
      throw InputError(source, "npy header", "header holds a non-text byte", "an ASCII Python dict literal");
    }
  }
  NpyArray array;
  HeaderParser(header, source).Parse(&array);
  const DtypeInfo info = ParseDtype(array.dtype, source);
  int64_t count = 1;
  for (int64_t d : array.shape) {
    if (!CheckedMultiply(count, d, &count))
      throw InputError(source, "header 'shape'", "element count overflows", "a shape that fits in memory");
  }
  int64_t payload_size = 0;
  if (!CheckedMultiply(count, info.item_size, &payload_size)) {
    throw InputError(source, "header 'shape'", "payload size overflows", "a shape that fits in memory");
  }
  const uint64_t available = bytes.size() - prefix - header_length;
  if (static_cast<uint64_t>(payload_size) != available) {
    throw InputError(source, "payload",
                     "shape " + ShapeRepr(array.shape) + " of " + array.dtype + " needs " +
                         std::to_string(payload_size) + " bytes but the file holds " + std::to_string(available) +
                         " after the header",
                     "shape x itemsize == payload size");
  }
  array.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(prefix + header_length), bytes.end());
  return array;
}

std::string SerializeNpy(const NpyArray& array) {
  const DtypeInfo info = ParseDtype(array.dtype, "npy array");
  RRR_CHECK(static_cast<int64_t>(array.data.size()) == array.NumElements() * info.item_size)
      << "npy data holds " << array.data.size() << " bytes, shape " << ShapeRepr(array.shape) << " of " << array.dtype
      << " needs " << array.NumElements() * info.item_size;
  // numpy.lib.format._write_array_header: keys sorted, "key: repr(value), " each.
  std::string header = "{'descr': '" + array.dtype + "', 'fortran_order': " + (array.fortran_order ? "True" : "False") +
                       ", 'shape': " + ShapeRepr(array.shape) + ", }";
  // Room for the growth axis to be rewritten in place (numpy >= 1.23 adds this padding).
  if (!array.shape.empty()) {
    const int64_t growth = array.fortran_order ? array.shape.back() : array.shape.front();
    const size_t digits = std::to_string(growth).size();
    if (digits < kGrowthAxisMaxDigits) header.append(kGrowthAxisMaxDigits - digits, ' ');
  }
  int major = 1;
  size_t length_size = 2;
  size_t total = kMagicSize + 2 + length_size + header.size() + 1;
  size_t padding = kArrayAlign - total % kArrayAlign;
  if (header.size() + 1 + padding > 65535) {
    major = 2;
    length_size = 4;
    total = kMagicSize + 2 + length_size + header.size() + 1;
    padding = kArrayAlign - total % kArrayAlign;
  }
  header.append(padding, ' ');
  header += '\n';
  std::string out(kMagic, kMagicSize);
  out += static_cast<char>(major);
  out += '\0';
  const uint64_t length = header.size();
  for (size_t i = 0; i < length_size; ++i) out += static_cast<char>((length >> (8 * i)) & 0xff);
  out += header;
  out.append(reinterpret_cast<const char*>(array.data.data()), array.data.size());
  return out;
}

NpyArray ReadNpy(const std::string& path) { return ParseNpy(ReadFileToString(path), path); }

void WriteNpy(const std::string& path, const NpyArray& array) { WriteFileAtomic(path, SerializeNpy(array)); }

}  // namespace rrr
