// rrr/reconstruct/metric_depth: per-frame metric depth maps from a folder, as RGB-D cameras, LiDAR
// projections and datasets ship them, resampled onto each frame's network grid
// (`rrr reconstruct --metric-depth DIR`, docs/streaming.md "Metric scale").
//
// The map of a frame is DIR/<image stem>.npy or .png, else DIR/<NNNNNN>.npy or .png with the
// frame's six-digit source index (video frames). `.npy`: any numeric dtype, shape H x W (or
// H x W x 1 / 1 x H x W), metres. `.png`: 16-bit single channel, times `png_scale` metres per unit
// (0.001 for millimetre PNGs such as ScanNet's; TUM RGB-D's 5000-per-metre PNGs need 0.0002).
// 0, negative and non-finite values are holes. The map covers the whole original image at any
// resolution of the same aspect ratio (within 1 %); it is resampled to the network input by the
// same resize and crop as the image, nearest neighbour (no interpolation across depth edges).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rrr/reconstruct/frame_source.h"

namespace rrr {

class MetricDepthFolder {
 public:
  // InputError if `dir` is not a directory or png_scale is not a positive number.
  MetricDepthFolder(std::string dir, double png_scale);

  // The file holding `frame`'s metric depth, or "" when the folder has none for it.
  std::string FileFor(const SourceFrame& frame) const;
  // `frame`'s metric depth on its network grid (width x height, row-major; holes are 0), or nullopt
  // when the folder has no file for it. InputError naming the file for an unreadable file, another
  // aspect ratio or an unsupported layout.
  std::optional<std::vector<float>> ForFrame(const SourceFrame& frame) const;

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  double png_scale_;
};

// Nearest-neighbour resampling of a metric map (map_width x map_height, covering the original
// image) onto `frame`'s network grid; InputError naming `source` when the aspect ratios differ.
std::vector<float> ResampleToNetworkGrid(const std::vector<float>& map, int map_width, int map_height,
                                         const SourceFrame& frame, const std::string& source);

}  // namespace rrr
