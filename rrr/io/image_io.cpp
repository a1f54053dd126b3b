// rrr/io/image_io: see image_io.h.
#include "rrr/io/image_io.h"

#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

cv::Mat Decode(const std::string& path) {
  const std::string bytes = ReadFileToString(path);
  if (bytes.empty()) throw InputError(path, "", "empty image file", "a PNG or JPEG image");
  cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat image;
  try {
    image = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path, "", std::string("cannot decode image: ") + e.what(), "a PNG or JPEG image");
  }
  if (image.empty()) throw InputError(path, "", "cannot decode image", "a PNG or JPEG image");
  return image;
}

std::string DepthName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32F: return "32-bit float";
    default: return "depth " + std::to_string(depth);
  }
}

std::string Extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

Image8 ToImage8(const cv::Mat& mat) {
  Image8 image(mat.cols, mat.rows, mat.channels());
  for (int y = 0; y < mat.rows; ++y) {
    std::copy(mat.ptr<uint8_t>(y), mat.ptr<uint8_t>(y) + static_cast<size_t>(mat.cols) * mat.channels(), image.Row(y));
  }
  return image;
}

void WriteEncoded(const std::string& path, const cv::Mat& mat, const std::vector<int>& params) {
  const std::string ext = Extension(path);
  std::vector<uint8_t> buffer;
  if (!cv::imencode(ext, mat, buffer, params)) {
    throw InputError(path, "", "cannot encode image", "a .png or .jpg path");
  }
  WriteFileAtomic(path, std::string(buffer.begin(), buffer.end()));
}

}  // namespace

Image8 ReadImageRgb8(const std::string& path) {
  const cv::Mat image = Decode(path);
  if (image.depth() != CV_8U) {
    throw InputError(path, "", DepthName(image.depth()) + " image where 8 bits per channel were expected",
                     "an 8-bit colour image");
  }
  cv::Mat rgb;
  switch (image.channels()) {
    case 1: cv::cvtColor(image, rgb, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(image, rgb, cv::COLOR_BGRA2RGB); break;
    default: throw InputError(path, "", std::to_string(image.channels()) + " channels", "1, 3 or 4 channels");
  }
  return ToImage8(rgb);
}

Image8 ReadImageGray8(const std::string& path) {
  const cv::Mat image = Decode(path);
  if (image.depth() != CV_8U || image.channels() != 1) {
    throw InputError(path, "",
                     DepthName(image.depth()) + " image with " + std::to_string(image.channels()) + " channels",
                     "an 8-bit single-channel image");
  }
  return ToImage8(image);
}

Image16 ReadImage16(const std::string& path) {
  const cv::Mat image = Decode(path);
  if (image.depth() != CV_16U || image.channels() != 1) {
    throw InputError(path, "",
                     DepthName(image.depth()) + " image with " + std::to_string(image.channels()) + " channels",
                     "a 16-bit single-channel PNG");
  }
  Image16 out;
  out.width = image.cols;
  out.height = image.rows;
  out.pixels.resize(static_cast<size_t>(image.cols) * image.rows);
  for (int y = 0; y < image.rows; ++y) {
    std::copy(image.ptr<uint16_t>(y), image.ptr<uint16_t>(y) + image.cols,
              out.pixels.begin() + static_cast<std::ptrdiff_t>(y) * image.cols);
  }
  return out;
}

void WriteImage8(const std::string& path, const Image8& image, int jpeg_quality) {
  RRR_CHECK(image.channels == 1 || image.channels == 3) << "WriteImage8: " << image.channels << " channels";
  RRR_CHECK(image.pixels.size() == static_cast<size_t>(image.width) * image.height * image.channels)
      << "WriteImage8: pixel buffer size";
  const std::string ext = Extension(path);
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg") {
    throw InputError(path, "", "unsupported image extension '" + ext + "'", ".png, .jpg or .jpeg");
  }
  cv::Mat mat(image.height, image.width, image.channels == 1 ? CV_8UC1 : CV_8UC3,
              const_cast<uint8_t*>(image.pixels.data()));
  cv::Mat bgr;
  if (image.channels == 3) {
    cv::cvtColor(mat, bgr, cv::COLOR_RGB2BGR);
  } else {
    bgr = mat;
  }
  std::vector<int> params;
  if (ext != ".png") params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  WriteEncoded(path, bgr, params);
}

void WriteImage16(const std::string& path, const Image16& image) {
  RRR_CHECK(image.pixels.size() == static_cast<size_t>(image.width) * image.height) << "WriteImage16: buffer size";
  if (Extension(path) != ".png") throw InputError(path, "", "16-bit images are written as PNG only", "a .png path");
  cv::Mat mat(image.height, image.width, CV_16UC1, const_cast<uint16_t*>(image.pixels.data()));
  WriteEncoded(path, mat, {});
}

}  // namespace rrr
