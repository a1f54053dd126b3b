// data_loaders/readers/reader_util: file-system and text helpers shared by the training-set
// readers (directory listings, number tables, JSON and gzipped JSON, image files), so every
// reader reports a missing or malformed file the same way: an InputError naming the file, the
// line or key, and what was expected.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "data_loaders/dataset.h"
#include "rrr/geometry/rigid3.h"

namespace rrr {

// Sorted names (not paths) of the sub-directories / regular files of `dir`. A file is listed
// when its name ends with `suffix` (all when empty). InputError when `dir` is not a directory.
std::vector<std::string> ListSubdirectories(const std::string& dir);
std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix = "");

bool IsDirectory(const std::string& path);
bool IsFile(const std::string& path);
// InputError(path, "", "<what> not found") unless it exists.
void RequireDirectory(const std::string& path, const std::string& what);
void RequireFile(const std::string& path, const std::string& what);

// a + "/" + b, without doubling separators.
std::string JoinPath(const std::string& a, const std::string& b);

// The rows of a whitespace- (or comma-) separated number table; blank lines and lines starting
// with '#' are skipped, `skip_header_lines` leading lines are dropped. Every row's line number
// (1-based) goes to `line_numbers` when given. InputError for a field that is not a number.
std::vector<std::vector<double>> ReadNumberTable(const std::string& path, int skip_header_lines = 0,
                                                 std::vector<long>* line_numbers = nullptr,
                                                 bool comma_separated = false);

// A 4x4 matrix stored as 16 numbers in a text file (4 lines of 4, ScanNet pose/intrinsic files).
Eigen::Matrix4d ReadMatrix4Text(const std::string& path);
// The 4x4 matrix of 16 row-major numbers; InputError(source, location) unless exactly 16 given.
Eigen::Matrix4d Matrix4FromRowMajor(const std::vector<double>& values, std::size_t first, const std::string& source,
                                    const std::string& location);

// A CSV file with a header line. Fields may be double-quoted (with "" for a quote inside), as
// HyperSim's metadata files are. Every row must have as many fields as the header.
struct CsvTable {
  std::string source;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<long> line_numbers;  // 1-based line of each row
  // Index of a header column; InputError(source, column) when absent.
  std::size_t Column(const std::string& name) const;
  // rows[row][Column(name)] parsed as a finite double; InputError naming line and column.
  double Number(std::size_t row, const std::string& name) const;
};
CsvTable ReadCsvFile(const std::string& path);
std::vector<std::string> SplitCsvLine(const std::string& line);

// Checks of values derived from a file's numbers, each an InputError(source, location) naming
// the file and the line or key:
// - the camera-to-world pose of a record is finite: finite stored numbers can still overflow in a
//   conversion (the SE(3) inverse of a w2c whose entries are near the largest double);
// - a stored quaternion has a finite, non-zero norm; returns its rotation (MatrixFromQuaternion's
//   own error cannot name the file);
// - a stored id or frame number is an integer in [min_value, 2^53] (exact in a double, so the
//   conversion is defined);
// - a stored image width / height is an integer in 1 .. 100000.
void RequireFinitePose(const Rigid3& world_from_cam, const std::string& source, const std::string& location);
Eigen::Matrix3d RotationFromStoredQuaternion(const Eigen::Quaterniond& q, const std::string& source,
                                             const std::string& location);
long long StoredInteger(double value, const std::string& source, const std::string& location, long long min_value = 0);
int StoredImageSize(double value, const std::string& source, const std::string& location);

// A depth map stored at another resolution than its image, brought to `size` by nearest-neighbour
// resampling (no blending across depth edges); unchanged when it already has that size.
cv::Mat DepthAtImageSize(const cv::Mat& depth, const cv::Size& size);

// JSON file / gzip-compressed JSON file (CO3D .jgz); InputError naming the file on a parse error.
nlohmann::json ReadJsonFile(const std::string& path);
nlohmann::json ReadGzipJsonFile(const std::string& path);
// Decompresses a whole gzip file; InputError naming the file when it is not valid gzip.
std::string ReadGzipFile(const std::string& path);
// Writes `contents` gzip-compressed (for fixtures and caches); atomic.
void WriteGzipFile(const std::string& path, const std::string& contents);

// j[key] as a number / array of numbers, with InputError(source, key path) when missing or mistyped.
double JsonNumber(const nlohmann::json& j, const std::string& key, const std::string& source);
std::vector<double> JsonNumbers(const nlohmann::json& j, const std::string& key, const std::string& source,
                                std::size_t expected_size = 0);
std::string JsonString(const nlohmann::json& j, const std::string& key, const std::string& source);

// One entry of a nerfstudio transforms.json "frames" array (DL3DV).
struct NerfstudioFrame {
  std::string file_path;   // as written, relative to the file's folder ("images/frame_00001.png")
  Eigen::Matrix4d c2w_gl;  // transform_matrix: camera-to-world with OpenGL camera axes
};
// The frames of the transforms.json `j` read from `path`, sorted by file_path; InputError naming the
// file and the frame when "frames" is missing or an entry lacks file_path or a 4x4 transform_matrix.
std::vector<NerfstudioFrame> ReadNerfstudioFrames(const nlohmann::json& j, const std::string& path);

// Image files. RGB: 8-bit colour (PNG / JPEG), returned CV_8UC3 in RGB order. Uint16: a
// single-channel 16-bit PNG, CV_16UC1. Float: single-channel float (EXR), CV_32FC1. Each is an
// InputError naming the file when it is missing, unreadable or of another type.
cv::Mat ReadRgbImage(const std::string& path);
cv::Mat ReadUint16Image(const std::string& path);
cv::Mat ReadGrayImage(const std::string& path);  // 8-bit single channel (masks), CV_8UC1
cv::Mat ReadFloatExr(const std::string& path);

// Writers for test fixtures and caches (atomic): RGB CV_8UC3 -> PNG/JPEG by extension,
// CV_16UC1 / CV_8UC1 -> PNG, CV_32FC1 -> EXR. Parent folders are created.
void WriteRgbImage(const std::string& path, const cv::Mat& rgb);
void WriteSingleChannelImage(const std::string& path, const cv::Mat& image);

// A Dataset whose sequence names are known when it is opened (already filtered by
// options.sequences) and whose sequences are opened by one function. OpenSequence rejects a
// name that is not listed with an InputError naming the root.
class ListedDataset : public Dataset {
 public:
  using Opener = std::function<SequencePtr(const std::string& name)>;
  ListedDataset(DatasetInfo info, const DatasetOptions& options, std::vector<std::string> sequences, Opener opener);
  DatasetInfo Info() const override { return info_; }
  std::vector<std::string> ListSequences() const override { return sequences_; }
  SequencePtr OpenSequence(const std::string& name) const override;

 private:
  DatasetInfo info_;
  std::string root_;
  std::vector<std::string> sequences_;
  Opener opener_;
};

// The file stem's leading decimal number ("000123_left.png" -> 123), or -1 when it has none.
long long LeadingNumber(const std::string& file_name);
// The trailing number of a stem ("frame000123.jpg" / "rgb_00012.jpg" -> 123), or -1.
long long TrailingNumber(const std::string& file_name);
// File name without its last extension ("a/b.c.png" -> "b.c").
std::string FileStem(const std::string& file_name);

// Zero-padded decimal: ZeroPad(7, 4) == "0007".
std::string ZeroPad(long long value, int width);

}  // namespace rrr
