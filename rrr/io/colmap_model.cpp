// rrr/io/colmap_model: see colmap_model.h.
#include "rrr/io/colmap_model.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

struct ModelInfo {
  int id;
  const char* name;
  int num_params;
};
// COLMAP's camera models (src/colmap/sensor/models.h), by model id.
constexpr ModelInfo kModels[] = {{0, "SIMPLE_PINHOLE", 3},
                                 {1, "PINHOLE", 4},
                                 {2, "SIMPLE_RADIAL", 4},
                                 {3, "RADIAL", 5},
                                 {4, "OPENCV", 8},
                                 {5, "OPENCV_FISHEYE", 8},
                                 {6, "FULL_OPENCV", 12},
                                 {7, "FOV", 5},
                                 {8, "SIMPLE_RADIAL_FISHEYE", 4},
                                 {9, "RADIAL_FISHEYE", 5},
                                 {10, "THIN_PRISM_FISHEYE", 12}};

std::vector<std::string> Words(const std::string& line) {
  std::istringstream stream(line);
  std::vector<std::string> words;
  std::string w;
  while (stream >> w) words.push_back(w);
  return words;
}

// A track element names an image and one of its 2D points: both non-negative (COLMAP stores them
// as uint32; rrr keeps int, so ids from 2^31 on are refused rather than wrapped).
void RequireTrackElement(const std::pair<int, int>& element, const std::string& source, const std::string& location) {
  if (element.first < 0 || element.second < 0) {
    throw InputError(source, location,
                     "track element (" + std::to_string(element.first) + ", " + std::to_string(element.second) + ")",
                     "IMAGE_ID and POINT2D_IDX in 0 .. 2^31-1");
  }
}

int ParseInt32(const std::string& field, const std::string& source, const std::string& location) {
  const long long v = ParseInteger(field, source, location);
  if (v < std::numeric_limits<int32_t>::min() || v > std::numeric_limits<int32_t>::max()) {
    throw InputError(source, location, "'" + field + "' out of the int32 range", "a 32-bit id");
  }
  return static_cast<int>(v);
}

// Bounds-checked little-endian reader over a binary file's bytes.
class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, const std::string& source) : bytes_(bytes), source_(source) {}
  template <typename T>
  T Read(const std::string& what) {
    if (bytes_.size() - pos_ < sizeof(T)) {
      throw InputError(source_, "offset " + std::to_string(pos_), "file ends inside " + what, "a complete record");
    }
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string ReadString(const std::string& what) {
    const size_t end = bytes_.find('\0', pos_);
    if (end == std::string::npos) {
      throw InputError(source_, "offset " + std::to_string(pos_), "unterminated " + what, "a NUL-terminated string");
    }
    std::string value = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return value;
  }
  // A count whose records need at least `min_record_size` bytes each must fit in the file.
  uint64_t ReadCount(const std::string& what, size_t min_record_size) {
    const uint64_t count = Read<uint64_t>(what);
    if (count > (bytes_.size() - pos_) / min_record_size) {
      throw InputError(source_, "offset " + std::to_string(pos_ - 8),
                       what + " " + std::to_string(count) + " exceeds what the file can hold", "a consistent count");
    }
    return count;
  }
  void ExpectEnd() const {
    if (pos_ != bytes_.size()) {
      throw InputError(source_, "offset " + std::to_string(pos_),
                       std::to_string(bytes_.size() - pos_) + " trailing bytes", "the end of the file");
    }
  }
  size_t position() const { return pos_; }

 private:
  const std::string& bytes_;
  const std::string& source_;
  size_t pos_ = 0;
};

double RequireFinite(double value, const std::string& source, const std::string& location) {
  if (!std::isfinite(value)) throw InputError(source, location, "non-finite value", "a finite number");
  return value;
}

template <typename T>
void AppendBytes(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

void CheckCamera(const ColmapCamera& camera, const std::string& source, const std::string& location) {
  const int expected = ColmapModelNumParams(camera.model);
  if (expected < 0)
    throw InputError(source, location, "unknown camera model '" + camera.model + "'", "a COLMAP camera model");
  if (static_cast<int>(camera.params.size()) != expected) {
    throw InputError(source, location, camera.model + " with " + std::to_string(camera.params.size()) + " parameters",
                     std::to_string(expected) + " parameters");
  }
  if (camera.width <= 0 || camera.height <= 0) {
    throw InputError(source, location, "non-positive image size", "width, height > 0");
  }
}

}  // namespace

Rigid3 ColmapImage::CamFromWorld() const {
  Eigen::Quaterniond q(qvec[0], qvec[1], qvec[2], qvec[3]);
  q.normalize();
  return Rigid3(q.toRotationMatrix(), tvec);
}

void ColmapImage::SetCamFromWorld(const Rigid3& cam_from_world) {
  Eigen::Quaterniond q(cam_from_world.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // COLMAP's canonical sign: qw >= 0
  qvec = {q.w(), q.x(), q.y(), q.z()};
  tvec = cam_from_world.translation();
}

int ColmapModelNumParams(const std::string& model) {
  for (const auto& m : kModels) {
    if (model == m.name) return m.num_params;
  }
  return -1;
}

int ColmapModelId(const std::string& model) {
  for (const auto& m : kModels) {
    if (model == m.name) return m.id;
  }
  return -1;
}

std::string ColmapModelName(int model_id) {
  for (const auto& m : kModels) {
    if (m.id == model_id) return m.name;
  }
  return "";
}

std::map<int, ColmapCamera> ParseColmapCamerasText(const std::string& text, const std::string& source) {
  std::map<int, ColmapCamera> cameras;
  DataLines lines(text);
  std::string line;
  while (lines.Next(line)) {
    const std::vector<std::string> w = Words(line);
    const std::string loc = lines.location();
    if (w.size() < 4) throw InputError(source, loc, "too few fields", "CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    ColmapCamera camera;
    camera.camera_id = ParseInt32(w[0], source, loc);
    camera.model = w[1];
    camera.width = ParseInteger(w[2], source, loc);
    camera.height = ParseInteger(w[3], source, loc);
    for (size_t i = 4; i < w.size(); ++i) camera.params.push_back(ParseDouble(w[i], source, loc));
    CheckCamera(camera, source, loc);
    if (!cameras.emplace(camera.camera_id, camera).second) {
      throw InputError(source, loc, "duplicate camera id " + w[0], "unique ids");
    }
  }
  return cameras;
}

std::map<int, ColmapImage> ParseColmapImagesText(const std::string& text, const std::string& source) {
  std::map<int, ColmapImage> images;
  DataLines lines(text);
  std::string line;
  while (lines.Next(line)) {
    const std::string loc = lines.location();
    // NAME may contain spaces: it is everything after the ninth field.
    std::istringstream fields(line);
    std::vector<std::string> w(9);
    for (auto& f : w) {
      if (!(fields >> f))
        throw InputError(source, loc, "too few fields", "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    }
    std::string name;
    std::getline(fields, name);
    const size_t first = name.find_first_not_of(" \t");
    name = first == std::string::npos ? "" : name.substr(first);
    while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
    if (name.empty())
      throw InputError(source, loc, "image without a name", "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    ColmapImage image;
    image.image_id = ParseInt32(w[0], source, loc);
    for (int k = 0; k < 4; ++k) image.qvec[k] = ParseDouble(w[1 + k], source, loc);
    for (int k = 0; k < 3; ++k) image.tvec[k] = ParseDouble(w[5 + k], source, loc);
    image.camera_id = ParseInt32(w[8], source, loc);
    image.name = name;
    const double qnorm = std::sqrt(image.qvec[0] * image.qvec[0] + image.qvec[1] * image.qvec[1] +
                                   image.qvec[2] * image.qvec[2] + image.qvec[3] * image.qvec[3]);
    if (!(qnorm > 1e-12)) throw InputError(source, loc, "zero quaternion", "a rotation QW QX QY QZ");
    // The points2D line follows (it may be empty, but it must be there).
    std::string points_line;
    if (!lines.NextRaw(points_line)) {
      throw InputError(source, LineLocation(lines.line_number() + 1), "missing POINTS2D line after image " + w[0],
                       "(X Y POINT3D_ID)...");
    }
    const std::string points_loc = lines.location();
    const std::vector<std::string> p = Words(points_line);
    if (p.size() % 3 != 0) {
      throw InputError(source, points_loc, std::to_string(p.size()) + " fields", "triples X Y POINT3D_ID");
    }
    for (size_t i = 0; i < p.size(); i += 3) {
      ColmapPoint2D point;
      point.x = ParseDouble(p[i], source, points_loc);
      point.y = ParseDouble(p[i + 1], source, points_loc);
      point.point3D_id = ParseInteger(p[i + 2], source, points_loc);
      if (point.point3D_id < -1) throw InputError(source, points_loc, "point3D id below -1", "-1 or an id");
      image.points2D.push_back(point);
    }
    if (!images.emplace(image.image_id, image).second) {
      throw InputError(source, loc, "duplicate image id " + w[0], "unique ids");
    }
  }
  return images;
}

std::map<int64_t, ColmapPoint3D> ParseColmapPoints3DText(const std::string& text, const std::string& source) {
  std::map<int64_t, ColmapPoint3D> points;
  DataLines lines(text);
  std::string line;
  while (lines.Next(line)) {
    const std::string loc = lines.location();
    const std::vector<std::string> w = Words(line);
    if (w.size() < 8 || (w.size() - 8) % 2 != 0) {
      throw InputError(source, loc, std::to_string(w.size()) + " fields",
                       "POINT3D_ID X Y Z R G B ERROR and (IMAGE_ID POINT2D_IDX) pairs");
    }
    ColmapPoint3D point;
    point.point3D_id = ParseInteger(w[0], source, loc);
    for (int k = 0; k < 3; ++k) point.xyz[k] = ParseDouble(w[1 + k], source, loc);
    for (int k = 0; k < 3; ++k) {
      const long long c = ParseInteger(w[4 + k], source, loc);
      if (c < 0 || c > 255) throw InputError(source, loc, "colour component " + w[4 + k], "0..255");
      point.rgb[k] = static_cast<uint8_t>(c);
    }
    point.error = ParseDouble(w[7], source, loc);
    for (size_t i = 8; i < w.size(); i += 2) {
      point.track.emplace_back(ParseInt32(w[i], source, loc), ParseInt32(w[i + 1], source, loc));
      RequireTrackElement(point.track.back(), source, loc);
    }
    if (!points.emplace(point.point3D_id, point).second) {
      throw InputError(source, loc, "duplicate point3D id " + w[0], "unique ids");
    }
  }
  return points;
}

std::map<int, ColmapCamera> ParseColmapCamerasBinary(const std::string& bytes, const std::string& source) {
  BinaryReader reader(bytes, source);
  std::map<int, ColmapCamera> cameras;
  const uint64_t count = reader.ReadCount("camera count", 24);
  for (uint64_t i = 0; i < count; ++i) {
    const std::string loc = "camera " + std::to_string(i);
    ColmapCamera camera;
    camera.camera_id = reader.Read<int32_t>(loc);
    const int32_t model_id = reader.Read<int32_t>(loc);
    camera.model = ColmapModelName(model_id);
    if (camera.model.empty()) {
      throw InputError(source, loc, "unknown camera model id " + std::to_string(model_id), "0..10");
    }
    const uint64_t width = reader.Read<uint64_t>(loc), height = reader.Read<uint64_t>(loc);
    if (width > (1u << 30) || height > (1u << 30)) throw InputError(source, loc, "implausible image size", "< 2^30");
    camera.width = static_cast<int64_t>(width);
    camera.height = static_cast<int64_t>(height);
    camera.params.resize(static_cast<size_t>(ColmapModelNumParams(camera.model)));
    for (double& p : camera.params) p = RequireFinite(reader.Read<double>(loc), source, loc);
    CheckCamera(camera, source, loc);
    if (!cameras.emplace(camera.camera_id, camera).second) {
      throw InputError(source, loc, "duplicate camera id " + std::to_string(camera.camera_id), "unique ids");
    }
  }
  reader.ExpectEnd();
  return cameras;
}

std::map<int, ColmapImage> ParseColmapImagesBinary(const std::string& bytes, const std::string& source) {
  BinaryReader reader(bytes, source);
  std::map<int, ColmapImage> images;
  const uint64_t count = reader.ReadCount("image count", 4 + 56 + 4 + 1 + 8);
  for (uint64_t i = 0; i < count; ++i) {
    const std::string loc = "image " + std::to_string(i);
    ColmapImage image;
    image.image_id = reader.Read<int32_t>(loc);
    for (double& q : image.qvec) q = RequireFinite(reader.Read<double>(loc), source, loc);
    for (int k = 0; k < 3; ++k) image.tvec[k] = RequireFinite(reader.Read<double>(loc), source, loc);
    image.camera_id = reader.Read<int32_t>(loc);
    image.name = reader.ReadString(loc + " name");
    // As the text reader: a zero quaternion has no rotation (found by tests/fuzz/colmap_fuzzer).
    const double qnorm = std::sqrt(image.qvec[0] * image.qvec[0] + image.qvec[1] * image.qvec[1] +
                                   image.qvec[2] * image.qvec[2] + image.qvec[3] * image.qvec[3]);
    if (!(qnorm > 1e-12)) throw InputError(source, loc, "zero quaternion", "a rotation QW QX QY QZ");
    const uint64_t num_points = reader.ReadCount(loc + " point2D count", 24);
    image.points2D.resize(static_cast<size_t>(num_points));
    for (ColmapPoint2D& p : image.points2D) {
      p.x = RequireFinite(reader.Read<double>(loc), source, loc);
      p.y = RequireFinite(reader.Read<double>(loc), source, loc);
      p.point3D_id = reader.Read<int64_t>(loc);
    }
    if (!images.emplace(image.image_id, image).second) {
      throw InputError(source, loc, "duplicate image id " + std::to_string(image.image_id), "unique ids");
    }
  }
  reader.ExpectEnd();
  return images;
}

std::map<int64_t, ColmapPoint3D> ParseColmapPoints3DBinary(const std::string& bytes, const std::string& source) {
  BinaryReader reader(bytes, source);
  std::map<int64_t, ColmapPoint3D> points;
  const uint64_t count = reader.ReadCount("point count", 8 + 24 + 3 + 8 + 8);
  for (uint64_t i = 0; i < count; ++i) {
    const std::string loc = "point " + std::to_string(i);
    ColmapPoint3D point;
    point.point3D_id = static_cast<int64_t>(reader.Read<uint64_t>(loc));
    for (int k = 0; k < 3; ++k) point.xyz[k] = RequireFinite(reader.Read<double>(loc), source, loc);
    for (int k = 0; k < 3; ++k) point.rgb[k] = reader.Read<uint8_t>(loc);
    point.error = RequireFinite(reader.Read<double>(loc), source, loc);
    const uint64_t track_length = reader.ReadCount(loc + " track length", 8);
    point.track.resize(static_cast<size_t>(track_length));
    for (auto& element : point.track) {
      element.first = reader.Read<int32_t>(loc);  // uint32 in COLMAP: above 2^31 reads negative
      element.second = reader.Read<int32_t>(loc);
      RequireTrackElement(element, source, loc);
    }
    if (!points.emplace(point.point3D_id, point).second) {
      throw InputError(source, loc, "duplicate point3D id " + std::to_string(point.point3D_id), "unique ids");
    }
  }
  reader.ExpectEnd();
  return points;
}

namespace {
// Reads the three files of one model in one encoding ("txt" or "bin") and checks that every
// image refers to a known camera.
template <typename CamerasParser, typename ImagesParser, typename PointsParser>
ColmapModel ReadColmapModelFiles(const std::string& dir, const std::string& extension, CamerasParser cameras,
                                 ImagesParser images, PointsParser points) {
  const std::string c = (fs::path(dir) / ("cameras." + extension)).string();
  const std::string i = (fs::path(dir) / ("images." + extension)).string();
  const std::string p = (fs::path(dir) / ("points3D." + extension)).string();
  ColmapModel model;
  model.cameras = cameras(ReadFileToString(c), c);
  model.images = images(ReadFileToString(i), i);
  model.points3D = points(ReadFileToString(p), p);
  for (const auto& [id, image] : model.images) {
    if (model.cameras.count(image.camera_id) == 0) {
      throw InputError(i, "image " + std::to_string(id), "unknown camera id " + std::to_string(image.camera_id),
                       "a camera of cameras." + extension);
    }
  }
  return model;
}
}  // namespace

ColmapModel ReadColmapModelText(const std::string& dir) {
  return ReadColmapModelFiles(dir, "txt", ParseColmapCamerasText, ParseColmapImagesText, ParseColmapPoints3DText);
}

ColmapModel ReadColmapModelBinary(const std::string& dir) {
  return ReadColmapModelFiles(dir, "bin", ParseColmapCamerasBinary, ParseColmapImagesBinary, ParseColmapPoints3DBinary);
}

ColmapModel ReadColmapModel(const std::string& dir) {
  if (fs::exists(fs::path(dir) / "cameras.bin")) return ReadColmapModelBinary(dir);
  if (fs::exists(fs::path(dir) / "cameras.txt")) return ReadColmapModelText(dir);
  throw InputError(dir, "", "no COLMAP model", "cameras/images/points3D as .bin or .txt");
}

void WriteColmapModelText(const std::string& dir, const ColmapModel& model) {
  CreateDirectories(dir);
  std::ostringstream cameras;
  cameras << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
          << "# Number of cameras: " << model.cameras.size() << "\n";
  for (const auto& [id, c] : model.cameras) {
    CheckCamera(c, "colmap model", "camera " + std::to_string(id));
    cameras << c.camera_id << " " << c.model << " " << c.width << " " << c.height;
    for (double p : c.params) cameras << " " << FormatDouble(p);
    cameras << "\n";
  }
  size_t observations = 0;
  for (const auto& [id, image] : model.images) observations += image.points2D.size();
  std::ostringstream images;
  images << "# Image list with two lines of data per image:\n"
         << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
         << "# Number of images: " << model.images.size() << ", mean observations per image: "
         << (model.images.empty() ? 0.0 : static_cast<double>(observations) / model.images.size()) << "\n";
  for (const auto& [id, im] : model.images) {
    images << im.image_id;
    for (double q : im.qvec) images << " " << FormatDouble(q);
    for (int k = 0; k < 3; ++k) images << " " << FormatDouble(im.tvec[k]);
    images << " " << im.camera_id << " " << im.name << "\n";
    for (size_t k = 0; k < im.points2D.size(); ++k) {
      const ColmapPoint2D& p = im.points2D[k];
      images << (k == 0 ? "" : " ") << FormatDouble(p.x) << " " << FormatDouble(p.y) << " " << p.point3D_id;
    }
    images << "\n";
  }
  size_t track_total = 0;
  for (const auto& [id, p] : model.points3D) track_total += p.track.size();
  std::ostringstream points;
  points << "# 3D point list with one line of data per point:\n"
         << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
         << "# Number of points: " << model.points3D.size() << ", mean track length: "
         << (model.points3D.empty() ? 0.0 : static_cast<double>(track_total) / model.points3D.size()) << "\n";
  for (const auto& [id, p] : model.points3D) {
    points << p.point3D_id << " " << FormatDouble(p.xyz[0]) << " " << FormatDouble(p.xyz[1]) << " "
           << FormatDouble(p.xyz[2]) << " " << int(p.rgb[0]) << " " << int(p.rgb[1]) << " " << int(p.rgb[2]) << " "
           << FormatDouble(p.error);
    for (const auto& [image_id, idx] : p.track) points << " " << image_id << " " << idx;
    points << "\n";
  }
  WriteFileAtomic((fs::path(dir) / "cameras.txt").string(), cameras.str());
  WriteFileAtomic((fs::path(dir) / "images.txt").string(), images.str());
  WriteFileAtomic((fs::path(dir) / "points3D.txt").string(), points.str());
}

void WriteColmapModelBinary(const std::string& dir, const ColmapModel& model) {
  CreateDirectories(dir);
  std::string cameras, images, points;
  AppendBytes(&cameras, static_cast<uint64_t>(model.cameras.size()));
  for (const auto& [id, c] : model.cameras) {
    CheckCamera(c, "colmap model", "camera " + std::to_string(id));
    AppendBytes(&cameras, static_cast<int32_t>(c.camera_id));
    AppendBytes(&cameras, static_cast<int32_t>(ColmapModelId(c.model)));
    AppendBytes(&cameras, static_cast<uint64_t>(c.width));
    AppendBytes(&cameras, static_cast<uint64_t>(c.height));
    for (double p : c.params) AppendBytes(&cameras, p);
  }
  AppendBytes(&images, static_cast<uint64_t>(model.images.size()));
  for (const auto& [id, im] : model.images) {
    RRR_CHECK(im.name.find('\0') == std::string::npos) << "image name with a NUL byte";
    AppendBytes(&images, static_cast<int32_t>(im.image_id));
    for (double q : im.qvec) AppendBytes(&images, q);
    for (int k = 0; k < 3; ++k) AppendBytes(&images, im.tvec[k]);
    AppendBytes(&images, static_cast<int32_t>(im.camera_id));
    images += im.name;
    images += '\0';
    AppendBytes(&images, static_cast<uint64_t>(im.points2D.size()));
    for (const ColmapPoint2D& p : im.points2D) {
      AppendBytes(&images, p.x);
      AppendBytes(&images, p.y);
      AppendBytes(&images, static_cast<int64_t>(p.point3D_id));
    }
  }
  AppendBytes(&points, static_cast<uint64_t>(model.points3D.size()));
  for (const auto& [id, p] : model.points3D) {
    AppendBytes(&points, static_cast<uint64_t>(p.point3D_id));
    for (int k = 0; k < 3; ++k) AppendBytes(&points, p.xyz[k]);
    for (int k = 0; k < 3; ++k) AppendBytes(&points, p.rgb[k]);
    AppendBytes(&points, p.error);
    AppendBytes(&points, static_cast<uint64_t>(p.track.size()));
    for (const auto& [image_id, idx] : p.track) {
      AppendBytes(&points, static_cast<int32_t>(image_id));
      AppendBytes(&points, static_cast<int32_t>(idx));
    }
  }
  WriteFileAtomic((fs::path(dir) / "cameras.bin").string(), cameras);
  WriteFileAtomic((fs::path(dir) / "images.bin").string(), images);
  WriteFileAtomic((fs::path(dir) / "points3D.bin").string(), points);
}

}  // namespace rrr
