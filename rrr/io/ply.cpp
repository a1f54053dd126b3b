// rrr/io/ply: see ply.h. Format reference: Greg Turk's PLY specification (binary
// little-endian subset), as Open3D / rply and plyfile read it.
#include "rrr/io/ply.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

constexpr int kCountDigits = 12;  // fixed-width vertex count, patched by PlyStreamWriter::Finish

enum class ScalarType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool ParseScalarType(const std::string& name, ScalarType* type, int* size) {
  static const struct {
    const char* name;
    ScalarType type;
    int size;
  } kTypes[] = {
      {"char", ScalarType::kInt8, 1},      {"int8", ScalarType::kInt8, 1},       {"uchar", ScalarType::kUint8, 1},
      {"uint8", ScalarType::kUint8, 1},    {"short", ScalarType::kInt16, 2},     {"int16", ScalarType::kInt16, 2},
      {"ushort", ScalarType::kUint16, 2},  {"uint16", ScalarType::kUint16, 2},   {"int", ScalarType::kInt32, 4},
      {"int32", ScalarType::kInt32, 4},    {"uint", ScalarType::kUint32, 4},     {"uint32", ScalarType::kUint32, 4},
      {"float", ScalarType::kFloat32, 4},  {"float32", ScalarType::kFloat32, 4}, {"double", ScalarType::kFloat64, 8},
      {"float64", ScalarType::kFloat64, 8}};
  for (const auto& t : kTypes) {
    if (name == t.name) {
      *type = t.type;
      *size = t.size;
      return true;
    }
  }
  return false;
}

// One little-endian value of type T at p (PLY records are unaligned).
template <typename T>
double LoadAs(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

double LoadScalar(const char* p, ScalarType type) {
  switch (type) {
    case ScalarType::kInt8: return LoadAs<int8_t>(p);
    case ScalarType::kUint8: return LoadAs<uint8_t>(p);
    case ScalarType::kInt16: return LoadAs<int16_t>(p);
    case ScalarType::kUint16: return LoadAs<uint16_t>(p);
    case ScalarType::kInt32: return LoadAs<int32_t>(p);
    case ScalarType::kUint32: return LoadAs<uint32_t>(p);
    case ScalarType::kFloat32: return LoadAs<float>(p);
    case ScalarType::kFloat64: return LoadAs<double>(p);
  }
  return 0.0;
}

struct Property {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  int size = 0;
  bool is_list = false;
  int offset = 0;  // within the element record (scalar properties only)
};

struct Element {
  std::string name;
  int64_t count = 0;
  std::vector<Property> properties;
  int stride = 0;
  bool has_list = false;
};

std::vector<std::string> SplitWords(const std::string& line) {
  std::istringstream stream(line);
  std::vector<std::string> words;
  std::string word;
  while (stream >> word) words.push_back(word);
  return words;
}

std::string HeaderText(bool with_colors, bool with_confidence, bool double_precision, int64_t count) {
  char count_text[32];
  std::snprintf(count_text, sizeof(count_text), "%0*lld", kCountDigits, static_cast<long long>(count));
  const char* coordinate = double_precision ? "double" : "float";
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by rrr\nelement vertex ";
  header += count_text;
  header += "\n";
  for (const char* axis : {"x", "y", "z"}) header += std::string("property ") + coordinate + " " + axis + "\n";
  if (with_colors) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (with_confidence) header += "property float confidence\n";
  header += "end_header\n";
  return header;
}

}  // namespace

struct PlyStreamWriter::Impl {
  Impl(const std::string& path, bool colors, bool confidence, const PlyWriteOptions& options)
      : writer(path), with_colors(colors), with_confidence(confidence), double_precision(options.double_precision) {}
  Impl(const std::string& path, const std::string& working_path, int64_t resume_at, bool colors, bool confidence,
       const PlyWriteOptions& options)
      : writer(path, working_path, resume_at),
        with_colors(colors),
        with_confidence(confidence),
        double_precision(options.double_precision) {}
  // Writes the final vertex count into `out`'s header and commits it.
  void PatchCountAndCommit(AtomicFileWriter& out, int64_t count) const {
    char count_text[32];
    std::snprintf(count_text, sizeof(count_text), "%0*lld", kCountDigits, static_cast<long long>(count));
    std::FILE* file = out.file();
    RRR_CHECK(std::fflush(file) == 0 && std::fseek(file, static_cast<long>(count_offset), SEEK_SET) == 0)
        << "cannot patch the PLY vertex count of " << out.path();
    RRR_CHECK(std::fwrite(count_text, 1, kCountDigits, file) == static_cast<size_t>(kCountDigits))
        << "cannot patch the PLY vertex count of " << out.path();
    RRR_CHECK(std::fseek(file, 0, SEEK_END) == 0) << "seek failed on " << out.path();
    out.Commit();
  }
  AtomicFileWriter writer;
  bool with_colors, with_confidence, double_precision;
  size_t count_offset = 0;
  std::string buffer;
  bool finished = false;
};

PlyStreamWriter::PlyStreamWriter(const std::string& path, bool with_colors, bool with_confidence,
                                 const PlyWriteOptions& options)
    : impl_(std::make_unique<Impl>(path, with_colors, with_confidence, options)) {
  const std::string header = HeaderText(with_colors, with_confidence, options.double_precision, 0);
  impl_->count_offset = header.find("element vertex ") + std::strlen("element vertex ");
  impl_->writer.Write(header);
}

PlyStreamWriter::PlyStreamWriter(const std::string& path, const std::string& working_path, int64_t resume_at,
                                 int64_t count, bool with_colors, bool with_confidence, const PlyWriteOptions& options)
    : impl_(std::make_unique<Impl>(path, working_path, resume_at, with_colors, with_confidence, options)) {
  const std::string header = HeaderText(with_colors, with_confidence, options.double_precision, 0);
  impl_->count_offset = header.find("element vertex ") + std::strlen("element vertex ");
  if (resume_at < 0) {
    impl_->writer.Write(header);
  } else {
    RRR_CHECK(count >= 0 && resume_at >= static_cast<int64_t>(header.size())) << "bad PLY resume point";
    count_ = count;
  }
}

PlyStreamWriter::~PlyStreamWriter() = default;

int64_t PlyStreamWriter::Flush() {
  RRR_CHECK(!impl_->finished) << "PlyStreamWriter::Flush after Finish";
  impl_->writer.Write(impl_->buffer);
  impl_->buffer.clear();
  return impl_->writer.Flush();
}

void PlyStreamWriter::FinishCopy() {
  Flush();
  std::unique_ptr<AtomicFileWriter> copy = impl_->writer.CopyForCommit();
  impl_->PatchCountAndCommit(*copy, count_);
}

void PlyStreamWriter::Add(const Eigen::Vector3d& point, const std::array<uint8_t, 3>& color, float confidence) {
  RRR_CHECK(!impl_->finished) << "PlyStreamWriter::Add after Finish";
  std::string& b = impl_->buffer;
  if (impl_->double_precision) {
    b.append(reinterpret_cast<const char*>(point.data()), 3 * sizeof(double));
  } else {
    const float xyz[3] = {static_cast<float>(point.x()), static_cast<float>(point.y()), static_cast<float>(point.z())};
    b.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  if (impl_->with_colors) b.append(reinterpret_cast<const char*>(color.data()), 3);
  if (impl_->with_confidence) b.append(reinterpret_cast<const char*>(&confidence), sizeof(float));
  ++count_;
  if (b.size() >= (1u << 20)) {
    impl_->writer.Write(b);
    b.clear();
  }
}

void PlyStreamWriter::Finish() {
  RRR_CHECK(!impl_->finished) << "PlyStreamWriter::Finish called twice";
  impl_->writer.Write(impl_->buffer);
  impl_->buffer.clear();
  impl_->PatchCountAndCommit(impl_->writer, count_);
  impl_->finished = true;
}

void WritePly(const std::string& path, const PointCloud& cloud, const PlyWriteOptions& options) {
  RRR_CHECK(cloud.colors.empty() || cloud.colors.size() == cloud.points.size())
      << "PLY colours for " << cloud.colors.size() << " of " << cloud.points.size() << " points";
  RRR_CHECK(cloud.confidence.empty() || cloud.confidence.size() == cloud.points.size())
      << "PLY confidences for " << cloud.confidence.size() << " of " << cloud.points.size() << " points";
  PlyStreamWriter writer(path, !cloud.colors.empty(), !cloud.confidence.empty(), options);
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    writer.Add(cloud.points[i], cloud.colors.empty() ? std::array<uint8_t, 3>{0, 0, 0} : cloud.colors[i],
               cloud.confidence.empty() ? 0.0f : cloud.confidence[i]);
  }
  writer.Finish();
}

PointCloud ParsePly(const std::string& bytes, const std::string& source) {
  // Header: lines up to and including "end_header\n".
  const std::string terminator = "end_header";
  size_t pos = 0;
  long line_number = 0;
  std::vector<Element> elements;
  bool have_format = false, have_end = false;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) break;
    std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_number == 1) {
      if (line != "ply") throw InputError(source, LineLocation(1), "not a PLY file", "the first line 'ply'");
      continue;
    }
    const std::vector<std::string> words = SplitWords(line);
    if (words.empty()) continue;
    const std::string& keyword = words[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (words.size() != 3 || words[2] != "1.0") {
        throw InputError(source, LineLocation(line_number), "malformed format line",
                         "'format binary_little_endian 1.0'");
      }
      if (words[1] != "binary_little_endian") {
        throw InputError(source, LineLocation(line_number), "PLY format '" + words[1] + "' is not supported",
                         "binary_little_endian");
      }
      have_format = true;
    } else if (keyword == "element") {
      if (words.size() != 3)
        throw InputError(source, LineLocation(line_number), "malformed element line", "'element NAME COUNT'");
      Element element;
      element.name = words[1];
      char* tail = nullptr;
      const long long count = std::strtoll(words[2].c_str(), &tail, 10);
      if (*tail != '\0' || count < 0 || words[2][0] == '-') {
        throw InputError(source, LineLocation(line_number), "bad element count '" + words[2] + "'",
                         "a non-negative integer");
      }
      element.count = count;
      elements.push_back(element);
    } else if (keyword == "property") {
      if (elements.empty())
        throw InputError(source, LineLocation(line_number), "property before any element", "'element' first");
      Property property;
      if (words.size() == 5 && words[1] == "list") {
        ScalarType t;
        int s;
        if (!ParseScalarType(words[2], &t, &s) || !ParseScalarType(words[3], &t, &s)) {
          throw InputError(source, LineLocation(line_number), "unknown list property type", "PLY scalar types");
        }
        property.is_list = true;
        property.name = words[4];
        elements.back().has_list = true;
      } else if (words.size() == 3) {
        if (!ParseScalarType(words[1], &property.type, &property.size)) {
          throw InputError(source, LineLocation(line_number), "unknown property type '" + words[1] + "'",
                           "char, uchar, short, ushort, int, uint, float, double (or int8 ... float64)");
        }
        property.name = words[2];
        property.offset = elements.back().stride;
        elements.back().stride += property.size;
      } else {
        throw InputError(source, LineLocation(line_number), "malformed property line", "'property TYPE NAME'");
      }
      for (const Property& other : elements.back().properties) {
        if (other.name == property.name) {
          throw InputError(source, LineLocation(line_number), "duplicate property '" + property.name + "'",
                           "unique names");
        }
      }
      elements.back().properties.push_back(property);
    } else if (keyword == terminator) {
      have_end = true;
      break;
    } else {
      throw InputError(source, LineLocation(line_number), "unknown header keyword '" + keyword + "'",
                       "format, comment, obj_info, element, property or end_header");
    }
  }
  if (line_number == 0) throw InputError(source, "", "not a PLY file", "the first line 'ply'");
  if (!have_end) throw InputError(source, "header", "no end_header line", "a complete PLY header");
  if (!have_format) throw InputError(source, "header", "no format line", "'format binary_little_endian 1.0'");

  // Skip fixed-size elements before the vertices; lists there cannot be skipped without parsing.
  size_t offset = pos;
  const Element* vertex = nullptr;
  for (const Element& element : elements) {
    if (element.name == "vertex") {
      vertex = &element;
      break;
    }
    if (element.has_list) {
      throw InputError(source, "element '" + element.name + "'", "list properties before the vertex element",
                       "the vertex element first, or fixed-size elements before it");
    }
    const uint64_t size = static_cast<uint64_t>(element.count) * static_cast<uint64_t>(element.stride);
    if (element.stride > 0 && static_cast<uint64_t>(element.count) > (bytes.size() - offset) / element.stride) {
      throw InputError(source, "element '" + element.name + "'", "data truncated", "the element data in the file");
    }
    offset += size;
  }
  if (vertex == nullptr) throw InputError(source, "header", "no vertex element", "'element vertex N'");
  if (vertex->has_list)
    throw InputError(source, "element 'vertex'", "list property on the vertex element", "scalar properties");
  const Property *x = nullptr, *y = nullptr, *z = nullptr, *red = nullptr, *green = nullptr, *blue = nullptr,
                 *confidence = nullptr;
  for (const Property& p : vertex->properties) {
    if (p.name == "x") x = &p;
    else if (p.name == "y") y = &p;
    else if (p.name == "z") z = &p;
    else if (p.name == "red" || p.name == "r") red = &p;
    else if (p.name == "green" || p.name == "g") green = &p;
    else if (p.name == "blue" || p.name == "b") blue = &p;
    else if (p.name == "confidence" || p.name == "conf") confidence = &p;
  }
  for (const Property* p : {x, y, z}) {
    if (p == nullptr)
      throw InputError(source, "element 'vertex'", "missing x, y or z property", "float or double x, y, z");
    if (p->type != ScalarType::kFloat32 && p->type != ScalarType::kFloat64) {
      throw InputError(source, "property '" + p->name + "'", "coordinate is not float or double",
                       "float or double x, y, z");
    }
  }
  const bool has_colors = red != nullptr && green != nullptr && blue != nullptr;
  if ((red != nullptr || green != nullptr || blue != nullptr) && !has_colors) {
    throw InputError(source, "element 'vertex'", "incomplete colour properties", "red, green and blue together");
  }
  if (has_colors) {
    for (const Property* p : {red, green, blue}) {
      if (p->type != ScalarType::kUint8 && p->type != ScalarType::kFloat32 && p->type != ScalarType::kFloat64) {
        throw InputError(source, "property '" + p->name + "'", "unsupported colour type",
                         "uchar (0-255) or float (0-1)");
      }
    }
  }
  if (confidence != nullptr && confidence->type != ScalarType::kFloat32 && confidence->type != ScalarType::kFloat64) {
    throw InputError(source, "property 'confidence'", "unsupported confidence type", "float or double");
  }
  const uint64_t available = bytes.size() - std::min<uint64_t>(offset, bytes.size());
  if (vertex->stride == 0 || static_cast<uint64_t>(vertex->count) > available / vertex->stride) {
    throw InputError(source, "element 'vertex'",
                     "file holds " + std::to_string(available) + " data bytes, " + std::to_string(vertex->count) +
                         " vertices of " + std::to_string(vertex->stride) + " bytes need more",
                     "the complete vertex data");
  }
  PointCloud cloud;
  const size_t n = static_cast<size_t>(vertex->count);
  cloud.points.resize(n);
  if (has_colors) cloud.colors.resize(n);
  if (confidence != nullptr) cloud.confidence.resize(n);
  auto color_value = [](const char* p, const Property* property) -> uint8_t {
    const double v = LoadScalar(p + property->offset, property->type);
    if (property->type == ScalarType::kUint8) return static_cast<uint8_t>(v);
    const double scaled = std::round(std::clamp(v, 0.0, 1.0) * 255.0);
    return static_cast<uint8_t>(std::isfinite(scaled) ? scaled : 0.0);
  };
  for (size_t i = 0; i < n; ++i) {
    const char* record = bytes.data() + offset + i * static_cast<size_t>(vertex->stride);
    cloud.points[i] = Eigen::Vector3d(LoadScalar(record + x->offset, x->type), LoadScalar(record + y->offset, y->type),
                                      LoadScalar(record + z->offset, z->type));
    if (has_colors) cloud.colors[i] = {color_value(record, red), color_value(record, green), color_value(record, blue)};
    if (confidence != nullptr) {
      cloud.confidence[i] = static_cast<float>(LoadScalar(record + confidence->offset, confidence->type));
    }
  }
  return cloud;
}

PointCloud ReadPly(const std::string& path) { return ParsePly(ReadFileToString(path), path); }

}  // namespace rrr
