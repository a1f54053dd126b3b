// data_loaders/conversions: unit, axis and file-encoding conversions of the dataset readers.
#include "data_loaders/conversions.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

#include <hdf5.h>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/colmap_model.h"

namespace rrr {
namespace {

constexpr float kSintelTag = 202021.25f;

void RequireType(const cv::Mat& m, int type, const std::string& source, const char* expected) {
  if (m.empty() || m.type() != type) {
    throw InputError(source, "", m.empty() ? "image is empty" : "image has the wrong pixel type", expected);
  }
}

// Little-endian reads from a byte buffer; the caller has checked the length.
template <typename T>
T ReadLe(const std::string& bytes, std::size_t offset) {
  static_assert(sizeof(T) <= 8, "scalar");
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;  // hosts are little-endian (x86-64, aarch64), as the files are
}

template <typename T>
void AppendLe(std::string& bytes, T value) {
  char buffer[sizeof(T)];
  std::memcpy(buffer, &value, sizeof(T));
  bytes.append(buffer, sizeof(T));
}

}  // namespace

// ---- Depth units --------------------------------------------------------------------------

cv::Mat DepthFromUint16(const cv::Mat& raw, double metres_per_unit, const std::vector<uint16_t>& invalid_codes,
                        const std::string& source) {
  RequireType(raw, CV_16UC1, source, "a 16-bit single-channel depth image");
  RRR_CHECK(metres_per_unit > 0) << "metres_per_unit must be positive";
  cv::Mat depth(raw.size(), CV_32FC1);
  for (int r = 0; r < raw.rows; ++r) {
    const uint16_t* in = raw.ptr<uint16_t>(r);
    float* out = depth.ptr<float>(r);
    for (int c = 0; c < raw.cols; ++c) {
      const uint16_t v = in[c];
      const bool invalid = v == 0 || std::find(invalid_codes.begin(), invalid_codes.end(), v) != invalid_codes.end();
      out[c] = invalid ? 0.0f : static_cast<float>(v * metres_per_unit);
    }
  }
  return depth;
}

cv::Mat MaskOfUint16Code(const cv::Mat& raw, uint16_t code) {
  RRR_CHECK(raw.type() == CV_16UC1) << "MaskOfUint16Code needs CV_16UC1";
  cv::Mat mask(raw.size(), CV_8UC1);
  for (int r = 0; r < raw.rows; ++r) {
    const uint16_t* in = raw.ptr<uint16_t>(r);
    uint8_t* out = mask.ptr<uint8_t>(r);
    for (int c = 0; c < raw.cols; ++c) out[c] = in[c] == code ? 255 : 0;
  }
  return mask;
}

cv::Mat DepthFromFloat16Bits(const cv::Mat& raw, double scale, const std::string& source) {
  RequireType(raw, CV_16UC1, source, "a 16-bit single-channel PNG holding float16 bits");
  cv::Mat contiguous = raw.isContinuous() ? raw : raw.clone();
  // Same bytes, read as half floats: the PNG words are float16 bit patterns, not integers.
  const cv::Mat as_half(contiguous.rows, contiguous.cols, CV_16FC1, contiguous.data);
  cv::Mat depth;
  as_half.convertTo(depth, CV_32FC1, scale);
  for (int r = 0; r < depth.rows; ++r) {
    float* d = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      if (!std::isfinite(d[c]) || d[c] < 0.0f) d[c] = 0.0f;
    }
  }
  return depth;
}

cv::Mat Float16BitsFromDepth(const cv::Mat& depth) {
  RRR_CHECK(depth.type() == CV_32FC1) << "Float16BitsFromDepth needs CV_32FC1";
  cv::Mat half;
  depth.convertTo(half, CV_16FC1);
  return cv::Mat(half.rows, half.cols, CV_16UC1, half.data).clone();
}

cv::Mat ZDepthFromRayDistanceMap(const cv::Mat& distance, const PinholeIntrinsics& intrinsics, double pixel_offset) {
  RRR_CHECK(distance.type() == CV_32FC1) << "ZDepthFromRayDistanceMap needs CV_32FC1";
  cv::Mat depth(distance.size(), CV_32FC1);
  for (int r = 0; r < distance.rows; ++r) {
    const float* d = distance.ptr<float>(r);
    float* z = depth.ptr<float>(r);
    for (int c = 0; c < distance.cols; ++c) {
      z[c] = (std::isfinite(d[c]) && d[c] > 0.0f)
                 ? static_cast<float>(ZDepthFromRayDistance(d[c], intrinsics, c, r, pixel_offset))
                 : 0.0f;
    }
  }
  return depth;
}

cv::Mat DepthFromDisparity(const cv::Mat& disparity, double focal_times_baseline) {
  RRR_CHECK(disparity.type() == CV_32FC1) << "DepthFromDisparity needs CV_32FC1";
  cv::Mat depth(disparity.size(), CV_32FC1);
  for (int r = 0; r < disparity.rows; ++r) {
    const float* in = disparity.ptr<float>(r);
    float* out = depth.ptr<float>(r);
    for (int c = 0; c < disparity.cols; ++c) {
      out[c] = (std::isfinite(in[c]) && in[c] > 0.0f) ? static_cast<float>(focal_times_baseline / in[c]) : 0.0f;
    }
  }
  return depth;
}

void ZeroDepthOutsideRange(cv::Mat& depth, double min_depth, double max_depth) {
  RRR_CHECK(depth.type() == CV_32FC1) << "ZeroDepthOutsideRange needs CV_32FC1";
  for (int r = 0; r < depth.rows; ++r) {
    float* d = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      if (!(d[c] >= min_depth && d[c] <= max_depth)) d[c] = 0.0f;
    }
  }
}

// ---- Camera poses -------------------------------------------------------------------------

Rigid3 OpenCvFromOpenGlCamera(const Rigid3& world_from_cam_gl) {
  Eigen::Matrix3d r = world_from_cam_gl.rotation();
  r.col(1) = -r.col(1);
  r.col(2) = -r.col(2);
  return Rigid3(r, world_from_cam_gl.translation());
}

Rigid3 OpenCvFromOpenGlCamera(const Eigen::Matrix4d& world_from_cam_gl) {
  return OpenCvFromOpenGlCamera(Rigid3::FromMatrix(world_from_cam_gl));
}

Rigid3 WorldFromCamFromExtrinsic(const Rigid3& cam_from_world) { return cam_from_world.Inverse(); }

Rigid3 OpenCvFromNedCamera(const Rigid3& world_from_body) {
  // Columns: the OpenCV camera axes expressed in the body frame.
  Eigen::Matrix3d body_from_cv;
  body_from_cv << 0, 0, 1,  //
      1, 0, 0,              //
      0, 1, 0;
  return Rigid3(world_from_body.rotation() * body_from_cv, world_from_body.translation());
}

Rigid3 WorldFromCamFromPyTorch3D(const Eigen::Matrix3d& R, const Eigen::Vector3d& T) {
  Eigen::Matrix3d r_cv = R.transpose();
  r_cv.row(0) = -r_cv.row(0);
  r_cv.row(1) = -r_cv.row(1);
  const Eigen::Vector3d t_cv(-T.x(), -T.y(), T.z());
  return Rigid3(r_cv, t_cv).Inverse();
}

PinholeIntrinsics IntrinsicsFromPyTorch3DNdc(const Eigen::Vector2d& focal_length_ndc,
                                             const Eigen::Vector2d& principal_point_ndc, int width, int height,
                                             const std::string& format, const std::string& source) {
  if (width <= 0 || height <= 0) {
    throw InputError(source, "image_size", "image size is not positive", "width, height > 0");
  }
  double sx, sy;
  if (format == "ndc_isotropic") {
    sx = sy = std::min(width, height) / 2.0;
  } else if (format == "ndc_norm_image_bounds") {
    sx = width / 2.0;
    sy = height / 2.0;
  } else {
    throw InputError(source, "intrinsics_format", "unknown intrinsics format '" + format + "'",
                     "ndc_isotropic or ndc_norm_image_bounds");
  }
  PinholeIntrinsics k;
  k.fx = focal_length_ndc.x() * sx;
  k.fy = focal_length_ndc.y() * sy;
  k.cx = width / 2.0 - principal_point_ndc.x() * sx;
  k.cy = height / 2.0 - principal_point_ndc.y() * sy;
  return k;
}

PinholeIntrinsics IntrinsicsFromColmapCamera(const ColmapCamera& camera, const std::string& source,
                                             bool* has_distortion) {
  const std::string& m = camera.model;
  const auto& p = camera.params;
  const std::string where = "camera " + std::to_string(camera.camera_id);
  const int expected = ColmapModelNumParams(m);
  if (expected < 0 || static_cast<int>(p.size()) != expected) {
    throw InputError(source, where, "camera model " + m + " with " + std::to_string(p.size()) + " parameters",
                     "a known COLMAP model with its parameter count");
  }
  PinholeIntrinsics k;
  bool distorted = true;
  if (m == "SIMPLE_PINHOLE" || m == "SIMPLE_RADIAL" || m == "RADIAL" || m == "SIMPLE_RADIAL_FISHEYE" ||
      m == "RADIAL_FISHEYE") {
    k = PinholeIntrinsics{p[0], p[0], p[1] - 0.5, p[2] - 0.5};
    distorted = m != "SIMPLE_PINHOLE";
  } else if (m == "PINHOLE" || m == "OPENCV" || m == "FULL_OPENCV" || m == "OPENCV_FISHEYE" || m == "FOV" ||
             m == "THIN_PRISM_FISHEYE") {
    k = PinholeIntrinsics{p[0], p[1], p[2] - 0.5, p[3] - 0.5};
    distorted = m != "PINHOLE";
  } else {
    throw InputError(source, where, "unsupported camera model " + m, "a pinhole-based COLMAP model");
  }
  k.Check(source);
  if (has_distortion) *has_distortion = distorted;
  return k;
}

// ---- File encodings -----------------------------------------------------------------------

cv::Mat ReadSintelDepth(const std::string& path) {
  const std::string bytes = ReadFileToString(path);
  if (bytes.size() < 12) throw InputError(path, "header", "file too short for a .dpt header", "12 header bytes");
  const float tag = ReadLe<float>(bytes, 0);
  if (tag != kSintelTag) throw InputError(path, "tag", "not a Sintel .dpt file", "float32 tag 202021.25");
  const int32_t width = ReadLe<int32_t>(bytes, 4), height = ReadLe<int32_t>(bytes, 8);
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
    throw InputError(path, "size", "implausible size " + std::to_string(width) + "x" + std::to_string(height),
                     "positive width and height");
  }
  const std::size_t expected = 12 + static_cast<std::size_t>(width) * height * 4;
  if (bytes.size() != expected) {
    throw InputError(
        path, "data", "file has " + std::to_string(bytes.size()) + " bytes",
        std::to_string(expected) + " bytes for " + std::to_string(width) + "x" + std::to_string(height) + " float32");
  }
  cv::Mat depth(height, width, CV_32FC1);
  std::memcpy(depth.data, bytes.data() + 12, expected - 12);
  for (int r = 0; r < height; ++r) {
    float* d = depth.ptr<float>(r);
    for (int c = 0; c < width; ++c) {
      if (!std::isfinite(d[c]) || d[c] < 0.0f) d[c] = 0.0f;
    }
  }
  return depth;
}

void WriteSintelDepth(const std::string& path, const cv::Mat& depth) {
  RRR_CHECK(depth.type() == CV_32FC1) << "WriteSintelDepth needs CV_32FC1";
  std::string bytes;
  AppendLe<float>(bytes, kSintelTag);
  AppendLe<int32_t>(bytes, depth.cols);
  AppendLe<int32_t>(bytes, depth.rows);
  for (int r = 0; r < depth.rows; ++r) bytes.append(depth.ptr<char>(r), depth.cols * sizeof(float));
  WriteFileAtomic(path, bytes);
}

SintelCamera ReadSintelCamera(const std::string& path) {
  const std::string bytes = ReadFileToString(path);
  const std::size_t expected = 4 + 21 * 8;
  if (bytes.size() < 4 || ReadLe<float>(bytes, 0) != kSintelTag) {
    throw InputError(path, "tag", "not a Sintel .cam file", "float32 tag 202021.25");
  }
  if (bytes.size() != expected) {
    throw InputError(path, "data", "file has " + std::to_string(bytes.size()) + " bytes",
                     std::to_string(expected) + " bytes (tag, 9 + 12 float64)");
  }
  double v[21];
  for (int i = 0; i < 21; ++i) {
    v[i] = ReadLe<double>(bytes, 4 + 8 * i);
    if (!std::isfinite(v[i])) throw InputError(path, "value " + std::to_string(i), "not finite", "finite numbers");
  }
  SintelCamera camera;
  for (int i = 0; i < 9; ++i) camera.K(i / 3, i % 3) = v[i];
  Eigen::Matrix<double, 3, 4> m;
  for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = v[9 + i];
  camera.cam_from_world = Rigid3::FromMatrix(m);
  return camera;
}

void WriteSintelCamera(const std::string& path, const SintelCamera& camera) {
  std::string bytes;
  AppendLe<float>(bytes, kSintelTag);
  for (int i = 0; i < 9; ++i) AppendLe<double>(bytes, camera.K(i / 3, i % 3));
  const Eigen::Matrix<double, 3, 4> m = camera.cam_from_world.Matrix3x4();
  for (int i = 0; i < 12; ++i) AppendLe<double>(bytes, m(i / 4, i % 4));
  WriteFileAtomic(path, bytes);
}

cv::Mat ReadRawFloat32Depth(const std::string& path, int width, int height) {
  if (width <= 0 || height <= 0)
    throw InputError(path, "size", "image size unknown or not positive", "width, height > 0");
  const std::string bytes = ReadFileToString(path);
  const std::size_t expected = static_cast<std::size_t>(width) * height * 4;
  if (bytes.size() != expected) {
    throw InputError(path, "data", "raw depth has " + std::to_string(bytes.size()) + " bytes",
                     std::to_string(expected) + " bytes (" + std::to_string(width) + "x" + std::to_string(height) +
                         " float32, no header)");
  }
  cv::Mat depth(height, width, CV_32FC1);
  std::memcpy(depth.data, bytes.data(), expected);
  for (int r = 0; r < height; ++r) {
    float* d = depth.ptr<float>(r);
    for (int c = 0; c < width; ++c) {
      if (!std::isfinite(d[c]) || d[c] < 0.0f) d[c] = 0.0f;
    }
  }
  return depth;
}

// ---- HDF5 ---------------------------------------------------------------------------------

namespace {

std::mutex& Hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

// Closes an HDF5 handle when it goes out of scope.
class Hdf5Handle {
 public:
  Hdf5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Hdf5Handle() {
    if (id_ >= 0) close_(id_);
  }
  Hdf5Handle(const Hdf5Handle&) = delete;
  Hdf5Handle& operator=(const Hdf5Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void SilenceHdf5Errors() {
  static const bool once = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become InputErrors, not stderr dumps
    return true;
  }();
  (void)once;
}

}  // namespace

int64_t Hdf5Array::size() const {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

Hdf5Array ReadHdf5Dataset(const std::string& path, const std::string& dataset_name) {
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  SilenceHdf5Errors();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path, "", "not a readable HDF5 file", "an HDF5 file");
  Hdf5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw InputError(path, "", "cannot open HDF5 file", "a readable HDF5 file");
  if (H5Lexists(file.get(), dataset_name.c_str(), H5P_DEFAULT) <= 0) {
    throw InputError(path, dataset_name, "HDF5 dataset not found", "a dataset named '" + dataset_name + "'");
  }
  Hdf5Handle dataset(H5Dopen2(file.get(), dataset_name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.ok()) throw InputError(path, dataset_name, "cannot open HDF5 dataset", "a numeric dataset");
  Hdf5Handle type(H5Dget_type(dataset.get()), H5Tclose);
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_FLOAT && type_class != H5T_INTEGER) {
    throw InputError(path, dataset_name, "HDF5 dataset is not numeric", "float or integer elements");
  }
  Hdf5Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 8) throw InputError(path, dataset_name, "unsupported HDF5 dataspace", "a simple array");
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  Hdf5Array array;
  int64_t count = 1;
  for (hsize_t d : dims) {
    if (d > (1ull << 31)) throw InputError(path, dataset_name, "HDF5 dimension too large", "< 2^31");
    array.shape.push_back(static_cast<int64_t>(d));
    count *= static_cast<int64_t>(d);
    if (count > (int64_t{1} << 30)) throw InputError(path, dataset_name, "HDF5 dataset too large", "< 2^30 elements");
  }
  array.values.resize(static_cast<std::size_t>(count));
  if (count > 0 && H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, array.values.data()) < 0) {
    throw InputError(path, dataset_name, "cannot read HDF5 dataset (corrupt or truncated file)", "readable data");
  }
  return array;
}

cv::Mat Hdf5ArrayToMat(const Hdf5Array& array, const std::string& source) {
  const auto& s = array.shape;
  const bool is_2d = s.size() == 2 || (s.size() == 3 && s[2] == 1);
  if (!is_2d || s[0] <= 0 || s[1] <= 0) {
    std::string shape;
    for (int64_t d : s) shape += (shape.empty() ? "" : "x") + std::to_string(d);
    throw InputError(source, "shape", "array has shape " + shape, "a 2D H x W array");
  }
  cv::Mat m(static_cast<int>(s[0]), static_cast<int>(s[1]), CV_32FC1);
  for (int r = 0; r < m.rows; ++r) {
    float* out = m.ptr<float>(r);
    for (int c = 0; c < m.cols; ++c)
      out[c] = static_cast<float>(array.values[static_cast<std::size_t>(r) * m.cols + c]);
  }
  return m;
}

void WriteHdf5Dataset(const std::string& path, const std::string& dataset_name, const std::vector<int64_t>& shape,
                      const std::vector<double>& values, bool as_float32) {
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  SilenceHdf5Errors();
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  int64_t count = 1;
  for (int64_t d : shape) count *= d;
  RRR_CHECK(count == static_cast<int64_t>(values.size())) << "HDF5 shape and value count differ";
  Hdf5Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw InputError(path, "", "cannot create HDF5 file", "a writable path");
  Hdf5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Hdf5Handle dataset(H5Dcreate2(file.get(), dataset_name.c_str(), as_float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE,
                                space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                     H5Dclose);
  if (!dataset.ok()) throw InputError(path, dataset_name, "cannot create HDF5 dataset", "a valid name");
  if (H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    throw InputError(path, dataset_name, "cannot write HDF5 dataset", "a writable file");
  }
}

}  // namespace rrr
