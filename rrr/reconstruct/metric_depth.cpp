// rrr/reconstruct/metric_depth: reading and resampling per-frame metric depth maps.
#include "rrr/reconstruct/metric_depth.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "rrr/core/error.h"
#include "rrr/io/image_io.h"
#include "rrr/io/npy.h"

namespace rrr {
namespace fs = std::filesystem;

MetricDepthFolder::MetricDepthFolder(std::string dir, double png_scale) : dir_(std::move(dir)), png_scale_(png_scale) {
  if (!fs::is_directory(dir_)) throw InputError(dir_, "", "not a directory", "a folder of per-frame metric depth maps");
  if (!(png_scale_ > 0.0) || !std::isfinite(png_scale_)) {
    throw InputError("--metric-depth-png-scale", "", std::to_string(png_scale_), "metres per PNG unit, > 0");
  }
}

std::string MetricDepthFolder::FileFor(const SourceFrame& frame) const {
  std::vector<std::string> stems;
  const std::string stem = fs::path(frame.name).stem().string();
  if (!stem.empty() && frame.name.find(' ') == std::string::npos) stems.push_back(stem);
  char index[32];
  std::snprintf(index, sizeof(index), "%06lld", static_cast<long long>(frame.source_index));
  stems.push_back(index);
  for (const std::string& s : stems) {
    for (const char* ext : {".npy", ".png"}) {
      const fs::path p = fs::path(dir_) / (s + ext);
      if (fs::is_regular_file(p)) return p.string();
    }
  }
  return "";
}

std::optional<std::vector<float>> MetricDepthFolder::ForFrame(const SourceFrame& frame) const {
  const std::string path = FileFor(frame);
  if (path.empty()) return std::nullopt;
  std::vector<float> map;
  int width = 0, height = 0;
  if (fs::path(path).extension() == ".png") {
    const Image16 png = ReadImage16(path);
    width = png.width;
    height = png.height;
    map.resize(png.pixels.size());
    for (std::size_t k = 0; k < map.size(); ++k) map[k] = static_cast<float>(png.pixels[k] * png_scale_);
  } else {
    const NpyArray a = ReadNpy(path);
    // Unit axes at either end are dropped (H x W x 1 and 1 x H x W).
    std::vector<int64_t> shape = a.shape;
    while (shape.size() > 2 && shape.back() == 1) shape.pop_back();
    while (shape.size() > 2 && shape.front() == 1) shape.erase(shape.begin());
    if (shape.size() != 2 || a.fortran_order || shape[0] < 1 || shape[1] < 1) {
      throw InputError(
          path, "shape",
          "a " + std::to_string(a.shape.size()) + "-d array" + (a.fortran_order ? " in Fortran order" : ""),
          "a C-order H x W array of depths in metres");
    }
    height = static_cast<int>(shape[0]);
    width = static_cast<int>(shape[1]);
    map = a.ToFloat32();
  }
  return ResampleToNetworkGrid(map, width, height, frame, path);
}

std::vector<float> ResampleToNetworkGrid(const std::vector<float>& map, int map_width, int map_height,
                                         const SourceFrame& frame, const std::string& source) {
  const int original_width = frame.original_width > 0 ? frame.original_width : frame.width;
  const int original_height = frame.original_height > 0 ? frame.original_height : frame.height;
  const double image_aspect = static_cast<double>(original_width) / original_height;
  const double map_aspect = static_cast<double>(map_width) / map_height;
  if (std::abs(map_aspect / image_aspect - 1.0) > 0.01) {
    throw InputError(source, "size", std::to_string(map_width) + " x " + std::to_string(map_height),
                     "the image's " + std::to_string(original_width) + " x " + std::to_string(original_height) +
                         " or another resolution of the same aspect ratio");
  }
  std::vector<float> out(static_cast<std::size_t>(frame.width) * frame.height, 0.0f);
  const double to_map_x = static_cast<double>(map_width) / original_width;
  const double to_map_y = static_cast<double>(map_height) / original_height;
  for (int v = 0; v < frame.height; ++v) {
    // The network pixel's centre in original-image coordinates (pixel edges at integers).
    const double y = (v + 0.5 + frame.crop_top) / frame.scale_y;
    const int my = std::min(map_height - 1, std::max(0, static_cast<int>(std::floor(y * to_map_y))));
    for (int u = 0; u < frame.width; ++u) {
      const double x = (u + 0.5 + frame.crop_left) / frame.scale_x;
      const int mx = std::min(map_width - 1, std::max(0, static_cast<int>(std::floor(x * to_map_x))));
      const float d = map[static_cast<std::size_t>(my) * map_width + mx];
      out[static_cast<std::size_t>(v) * frame.width + u] = std::isfinite(d) && d > 0.0f ? d : 0.0f;
    }
  }
  return out;
}

}  // namespace rrr
