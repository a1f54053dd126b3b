// rrr/io/known_intrinsics: see known_intrinsics.h.
#include "rrr/io/known_intrinsics.h"

#include <filesystem>
#include <sstream>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/colmap_model.h"
#include "rrr/io/npy.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace fs = std::filesystem;

namespace {

KnownIntrinsics FromMatrix(const std::vector<double>& m, const std::string& source) {
  if (m.size() != 9) {
    throw InputError(source, "", std::to_string(m.size()) + " numbers", "a 3x3 matrix: 9 numbers");
  }
  if (m[1] != 0.0 || m[3] != 0.0 || m[6] != 0.0 || m[7] != 0.0 || m[8] != 1.0) {
    throw InputError(source, "", "is not a pinhole matrix without skew", "[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  }
  KnownIntrinsics k;
  k.intrinsics = PinholeIntrinsics{m[0], m[4], m[2], m[5]};
  k.form = "matrix";
  return k;
}

KnownIntrinsics FromColmap(const std::map<int, ColmapCamera>& cameras, const std::string& source) {
  if (cameras.empty()) throw InputError(source, "", "holds no camera", "one COLMAP camera");
  const ColmapCamera& first = cameras.begin()->second;
  for (const auto& [id, c] : cameras) {
    if (c.model != first.model || c.params != first.params || c.width != first.width || c.height != first.height) {
      throw InputError(source, "camera " + std::to_string(id), "differs from camera " + std::to_string(first.camera_id),
                       "one camera for the whole input (rrr takes a single --intrinsics)");
    }
  }
  const std::vector<double>& p = first.params;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  size_t distortion_from = 0;
  if (first.model == "SIMPLE_PINHOLE" || first.model == "SIMPLE_RADIAL" || first.model == "RADIAL" ||
      first.model == "SIMPLE_RADIAL_FISHEYE" || first.model == "RADIAL_FISHEYE") {
    fx = fy = p.at(0);
    cx = p.at(1);
    cy = p.at(2);
    distortion_from = 3;
  } else if (first.model == "PINHOLE" || first.model == "OPENCV" || first.model == "FULL_OPENCV" ||
             first.model == "OPENCV_FISHEYE") {
    fx = p.at(0);
    fy = p.at(1);
    cx = p.at(2);
    cy = p.at(3);
    distortion_from = 4;
  } else {
    throw InputError(source, "camera " + std::to_string(first.camera_id), "model " + first.model + " is not supported",
                     "a pinhole camera (SIMPLE_PINHOLE, PINHOLE, or a radial / OpenCV model with zero distortion)");
  }
  for (size_t k = distortion_from; k < p.size(); ++k) {
    if (p[k] != 0.0) {
      throw InputError(source, "camera " + std::to_string(first.camera_id), first.model + " with non-zero distortion",
                       "undistorted images and a pinhole camera (COLMAP's image_undistorter makes them)");
    }
  }
  KnownIntrinsics k;
  k.intrinsics = PinholeIntrinsics{fx, fy, cx - 0.5, cy - 0.5};
  k.width = first.width;
  k.height = first.height;
  k.form = "colmap";
  return k;
}

}  // namespace

KnownIntrinsics ParseKnownIntrinsics(const std::string& argument) {
  KnownIntrinsics k;
  std::string source = argument;
  std::error_code not_a_file;  // a name too long for a path is just not one (found by fuzzing)
  if (fs::is_regular_file(argument, not_a_file)) {
    const std::string name = fs::path(argument).filename().string();
    const std::string ext = fs::path(argument).extension().string();
    if (name == "cameras.bin") {
      k = FromColmap(ParseColmapCamerasBinary(ReadFileToString(argument), argument), argument);
    } else if (ext == ".npy") {
      const NpyArray a = ReadNpy(argument);
      if (a.shape != std::vector<int64_t>{3, 3} || a.fortran_order) {
        throw InputError(argument, "shape", "is not (3, 3) in C order", "a 3x3 intrinsics matrix");
      }
      k = FromMatrix(a.ToFloat64(), argument);
    } else {
      const std::string text = ReadFileToString(argument);
      if (name == "cameras.txt") {
        k = FromColmap(ParseColmapCamerasText(text, argument), argument);
      } else {
        std::vector<double> values;
        std::istringstream lines(text);
        std::string line;
        for (long number = 1; std::getline(lines, line); ++number) {
          line = line.substr(0, line.find('#'));
          for (char& c : line) {
            if (c == ',' || c == '[' || c == ']' || c == ';') c = ' ';
          }
          std::istringstream words(line);
          for (std::string word; words >> word;) values.push_back(ParseDouble(word, argument, LineLocation(number)));
        }
        k = FromMatrix(values, argument);
      }
    }
  } else {
    source = "--intrinsics";
    std::vector<double> values;
    std::stringstream in(argument);
    std::string item;
    while (std::getline(in, item, ',')) {
      values.push_back(ParseDouble(item, "--intrinsics", "value " + std::to_string(values.size() + 1)));
    }
    if (values.size() != 4) {
      throw InputError("--intrinsics", argument, std::to_string(values.size()) + " values",
                       "fx,fy,cx,cy in pixels, a 3x3 matrix file, or a COLMAP cameras.txt / cameras.bin");
    }
    k.intrinsics = PinholeIntrinsics{values[0], values[1], values[2], values[3]};
    k.form = "values";
  }
  k.intrinsics.Check(source);
  return k;
}

}  // namespace rrr
