// data_loaders/readers/reader_util: shared helpers of the training-set readers.
#include "data_loaders/readers/reader_util.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace fs = std::filesystem;

std::vector<std::string> ListSubdirectories(const std::string& dir) {
  RequireDirectory(dir, "directory");
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_directory()) names.push_back(entry.path().filename().string());
  }
  if (ec) throw InputError(dir, "", "cannot list directory: " + ec.message());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix) {
  RequireDirectory(dir, "directory");
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      names.push_back(name);
    }
  }
  if (ec) throw InputError(dir, "", "cannot list directory: " + ec.message());
  std::sort(names.begin(), names.end());
  return names;
}

bool IsDirectory(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

bool IsFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

void RequireDirectory(const std::string& path, const std::string& what) {
  if (!IsDirectory(path)) throw InputError(path, "", what + " not found", "a directory");
}

void RequireFile(const std::string& path, const std::string& what) {
  if (!IsFile(path)) throw InputError(path, "", what + " not found", "a readable file");
}

std::string JoinPath(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (a.back() == '/') return a + b;
  return a + "/" + b;
}

std::vector<std::vector<double>> ReadNumberTable(const std::string& path, int skip_header_lines,
                                                 std::vector<long>* line_numbers, bool comma_separated) {
  const std::string text = ReadFileToString(path);
  std::istringstream in(text);
  std::vector<std::vector<double>> rows;
  if (line_numbers) line_numbers->clear();
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number <= skip_header_lines) continue;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (comma_separated) std::replace(line.begin(), line.end(), ',', ' ');
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    rows.push_back(ParseNumberLine(line, path, number));
    if (line_numbers) line_numbers->push_back(number);
  }
  return rows;
}

Eigen::Matrix4d Matrix4FromRowMajor(const std::vector<double>& values, std::size_t first, const std::string& source,
                                    const std::string& location) {
  if (values.size() < first + 16) {
    throw InputError(source, location,
                     "has " + std::to_string(values.size() - std::min(values.size(), first)) + " matrix values",
                     "16 numbers of a row-major 4x4 matrix");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = values[first + 4 * r + c];
  }
  return m;
}

Eigen::Matrix4d ReadMatrix4Text(const std::string& path) {
  // Non-finite entries are kept out by ParseNumberLine; ScanNet marks invalid poses with
  // "-inf", which therefore surfaces as an InputError the reader can catch and skip.
  const auto rows = ReadNumberTable(path);
  std::vector<double> values;
  for (const auto& row : rows) values.insert(values.end(), row.begin(), row.end());
  if (values.size() != 16) {
    throw InputError(path, "", "has " + std::to_string(values.size()) + " numbers", "16 numbers (a 4x4 matrix)");
  }
  return Matrix4FromRowMajor(values, 0, path, "matrix");
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        fields.back() += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      fields.emplace_back();
    } else if (ch != '\r') {
      fields.back() += ch;
    }
  }
  return fields;
}

CsvTable ReadCsvFile(const std::string& path) {
  const std::string text = ReadFileToString(path);
  std::istringstream in(text);
  CsvTable table;
  table.source = path;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<std::string> fields = SplitCsvLine(line);
    if (table.header.empty()) {
      table.header = std::move(fields);
      continue;
    }
    if (fields.size() != table.header.size()) {
      throw InputError(path, LineLocation(number), "has " + std::to_string(fields.size()) + " fields",
                       std::to_string(table.header.size()) + " fields, as the header");
    }
    table.rows.push_back(std::move(fields));
    table.line_numbers.push_back(number);
  }
  if (table.header.empty()) throw InputError(path, "", "empty CSV file", "a header line");
  return table;
}

std::size_t CsvTable::Column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw InputError(source, "column " + name, "missing from the header", "a column " + name);
  return static_cast<std::size_t>(it - header.begin());
}

double CsvTable::Number(std::size_t row, const std::string& name) const {
  RRR_CHECK(row < rows.size()) << "row " << row;
  return ParseDouble(rows[row][Column(name)], source, LineLocation(line_numbers[row]) + ", column " + name);
}

void RequireFinitePose(const Rigid3& world_from_cam, const std::string& source, const std::string& location) {
  if (!world_from_cam.AllFinite()) {
    throw InputError(source, location, "camera pose is not finite after conversion",
                     "a rotation and translation whose camera-to-world pose is finite");
  }
}

Eigen::Matrix3d RotationFromStoredQuaternion(const Eigen::Quaterniond& q, const std::string& source,
                                             const std::string& location) {
  const double norm = q.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    throw InputError(source, location, "quaternion norm is zero or not finite", "a non-zero quaternion");
  }
  return MatrixFromQuaternion(q);
}

long long StoredInteger(double value, const std::string& source, const std::string& location, long long min_value) {
  // 2^53: every integer up to it is exact in a double, and converting it to long long is defined.
  if (!(value >= static_cast<double>(min_value) && value <= 9007199254740992.0 && value == std::floor(value))) {
    throw InputError(source, location, "'" + FormatDouble(value) + "' is not an integer id",
                     "an integer from " + std::to_string(min_value));
  }
  return static_cast<long long>(value);
}

int StoredImageSize(double value, const std::string& source, const std::string& location) {
  if (!(value >= 1.0 && value <= 100000.0 && value == std::floor(value))) {
    throw InputError(source, location, "implausible image size " + FormatDouble(value),
                     "a positive integer size up to 100000");
  }
  return static_cast<int>(value);
}

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadFileToString(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "", std::string("invalid JSON: ") + e.what(), "a JSON document");
  }
}

std::string ReadGzipFile(const std::string& path) {
  RequireFile(path, "gzip file");
  gzFile file = gzopen(path.c_str(), "rb");
  if (!file) throw InputError(path, "", "cannot open", "a gzip file");
  std::string out;
  char buffer[1 << 16];
  for (;;) {
    const int n = gzread(file, buffer, sizeof(buffer));
    if (n < 0) {
      int code = 0;
      const std::string message = gzerror(file, &code);
      gzclose(file);
      throw InputError(path, "", "corrupt gzip data: " + message, "a gzip file");
    }
    if (n == 0) break;
    out.append(buffer, n);
  }
  gzclose(file);
  return out;
}

void WriteGzipFile(const std::string& path, const std::string& contents) {
  uLongf bound = compressBound(contents.size()) + 32;
  std::string out(bound, '\0');
  z_stream zs{};
  // windowBits 15 + 16: a gzip header and trailer instead of zlib's.
  RRR_CHECK(deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(contents.data()));
  zs.avail_in = static_cast<uInt>(contents.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  const std::size_t written = zs.total_out;
  deflateEnd(&zs);
  RRR_CHECK(rc == Z_STREAM_END) << "gzip compression of " << path << " failed";
  out.resize(written);
  CreateDirectories(fs::path(path).parent_path().string());
  WriteFileAtomic(path, out);
}

nlohmann::json ReadGzipJsonFile(const std::string& path) {
  const std::string text = ReadGzipFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "", std::string("invalid JSON after gunzip: ") + e.what(), "gzipped JSON");
  }
}

double JsonNumber(const nlohmann::json& j, const std::string& key, const std::string& source) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) {
    throw InputError(source, key, "missing or not a number", "a number");
  }
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(source, key, "not finite", "a finite number");
  return v;
}

std::vector<double> JsonNumbers(const nlohmann::json& j, const std::string& key, const std::string& source,
                                std::size_t expected_size) {
  if (!j.is_object() || !j.contains(key)) throw InputError(source, key, "missing", "an array of numbers");
  const nlohmann::json& a = j[key];
  std::vector<double> values;
  // Nested arrays (a 3x3 R as [[..],[..],[..]]) are flattened row by row.
  auto flatten = [&](auto&& self, const nlohmann::json& node) -> void {
    if (node.is_array()) {
      for (const auto& e : node) self(self, e);
    } else if (node.is_number()) {
      values.push_back(node.get<double>());
    } else {
      throw InputError(source, key, "holds a non-number", "an array of numbers");
    }
  };
  if (!a.is_array()) throw InputError(source, key, "not an array", "an array of numbers");
  flatten(flatten, a);
  for (double v : values) {
    if (!std::isfinite(v)) throw InputError(source, key, "holds a non-finite value", "finite numbers");
  }
  if (expected_size != 0 && values.size() != expected_size) {
    throw InputError(source, key, "has " + std::to_string(values.size()) + " numbers",
                     std::to_string(expected_size) + " numbers");
  }
  return values;
}

std::string JsonString(const nlohmann::json& j, const std::string& key, const std::string& source) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) {
    throw InputError(source, key, "missing or not a string", "a string");
  }
  return j[key].get<std::string>();
}

namespace {

cv::Mat ReadImageFile(const std::string& path, int flags, const std::string& what) {
  RequireFile(path, what);
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path, "", "cannot decode image: " + e.msg, what);
  }
  if (image.empty()) throw InputError(path, "", "cannot decode image", what);
  return image;
}

void EnableOpenExr() {
  // OpenCV reads OPENCV_IO_ENABLE_OPENEXR when it first handles an EXR file; a value the user
  // set explicitly is kept.
  static std::once_flag once;
  std::call_once(once, [] { setenv("OPENCV_IO_ENABLE_OPENEXR", "1", /*overwrite=*/0); });
}

}  // namespace

cv::Mat ReadRgbImage(const std::string& path) {
  cv::Mat bgr = ReadImageFile(path, cv::IMREAD_COLOR, "an 8-bit colour image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

cv::Mat ReadUint16Image(const std::string& path) {
  cv::Mat m = ReadImageFile(path, cv::IMREAD_UNCHANGED, "a single-channel 16-bit PNG");
  if (m.type() != CV_16UC1) {
    throw InputError(path, "", "image is not single-channel 16-bit", "a single-channel 16-bit PNG");
  }
  return m;
}

cv::Mat ReadGrayImage(const std::string& path) {
  cv::Mat m = ReadImageFile(path, cv::IMREAD_UNCHANGED, "an 8-bit mask image");
  if (m.type() == CV_8UC3) {
    cv::Mat gray;
    cv::cvtColor(m, gray, cv::COLOR_BGR2GRAY);
    return gray;
  }
  if (m.type() == CV_8UC4) {
    cv::Mat gray;
    cv::cvtColor(m, gray, cv::COLOR_BGRA2GRAY);
    return gray;
  }
  if (m.type() != CV_8UC1) throw InputError(path, "", "mask image is not 8-bit", "an 8-bit mask image");
  return m;
}

cv::Mat ReadFloatExr(const std::string& path) {
  EnableOpenExr();
  cv::Mat m = ReadImageFile(path, cv::IMREAD_UNCHANGED, "a float EXR image");
  if (m.type() == CV_32FC3) {  // some writers store depth in all three channels
    cv::Mat channels[3];
    cv::split(m, channels);
    m = channels[2];  // OpenCV returns BGR; the R channel is the first one written
  }
  if (m.type() != CV_32FC1) throw InputError(path, "", "EXR is not single-channel float", "a float EXR image");
  return m;
}

void WriteRgbImage(const std::string& path, const cv::Mat& rgb) {
  RRR_CHECK(rgb.type() == CV_8UC3) << "WriteRgbImage needs CV_8UC3";
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  const std::string ext = fs::path(path).extension().string();
  std::vector<uint8_t> bytes;
  RRR_CHECK(cv::imencode(ext, bgr, bytes)) << "cannot encode " << path;
  CreateDirectories(fs::path(path).parent_path().string());
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

void WriteSingleChannelImage(const std::string& path, const cv::Mat& image) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".exr") EnableOpenExr();
  std::vector<uint8_t> bytes;
  RRR_CHECK(cv::imencode(ext, image, bytes)) << "cannot encode " << path;
  CreateDirectories(fs::path(path).parent_path().string());
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

ListedDataset::ListedDataset(DatasetInfo info, const DatasetOptions& options, std::vector<std::string> sequences,
                             Opener opener)
    : info_(std::move(info)),
      root_(options.root),
      sequences_(FilterSequences(sequences, options)),
      opener_(std::move(opener)) {}

SequencePtr ListedDataset::OpenSequence(const std::string& name) const {
  if (std::find(sequences_.begin(), sequences_.end(), name) == sequences_.end()) {
    throw InputError(root_, "sequence", "unknown " + info_.name + " sequence '" + name + "'",
                     "one of the " + std::to_string(sequences_.size()) + " listed sequences");
  }
  return opener_(name);
}

long long LeadingNumber(const std::string& file_name) {
  const std::string name = fs::path(file_name).filename().string();
  std::size_t n = 0;
  while (n < name.size() && n < 18 && std::isdigit(static_cast<unsigned char>(name[n]))) ++n;
  return n == 0 ? -1 : std::stoll(name.substr(0, n));
}

std::string FileStem(const std::string& file_name) { return fs::path(file_name).stem().string(); }

long long TrailingNumber(const std::string& file_name) {
  const std::string stem = FileStem(file_name);
  std::size_t n = 0;
  while (n < stem.size() && n < 18 && std::isdigit(static_cast<unsigned char>(stem[stem.size() - 1 - n]))) ++n;
  return n == 0 ? -1 : std::stoll(stem.substr(stem.size() - n));
}

std::string ZeroPad(long long value, int width) {
  std::string s = std::to_string(value);
  if (static_cast<int>(s.size()) < width) s.insert(0, width - s.size(), '0');
  return s;
}

cv::Mat DepthAtImageSize(const cv::Mat& depth, const cv::Size& size) {
  if (depth.size() == size) return depth;
  cv::Mat resized;
  cv::resize(depth, resized, size, 0, 0, cv::INTER_NEAREST);
  return resized;
}

std::vector<NerfstudioFrame> ReadNerfstudioFrames(const nlohmann::json& j, const std::string& path) {
  if (!j.contains("frames") || !j["frames"].is_array()) throw InputError(path, "frames", "missing", "a frames list");
  std::vector<NerfstudioFrame> frames;
  for (std::size_t i = 0; i < j["frames"].size(); ++i) {
    const nlohmann::json& f = j["frames"][i];
    const std::string where = path + " [frame " + std::to_string(i) + "]";
    frames.push_back(
        {JsonString(f, "file_path", where),
         Matrix4FromRowMajor(JsonNumbers(f, "transform_matrix", where, 16), 0, where, "transform_matrix")});
  }
  std::sort(frames.begin(), frames.end(),
            [](const NerfstudioFrame& a, const NerfstudioFrame& b) { return a.file_path < b.file_path; });
  return frames;
}

}  // namespace rrr
