// data_loaders/clip_shape: the network input shape of a training clip, for datasets of any shape.
//
// Every view of a clip is preprocessed to the clip's shape, and the trainer batches clips of one
// shape together (aspect-ratio buckets), so a mixture of 4:3, 16:9, KITTI-wide and portrait
// datasets trains in one run. Modes (ClipShapeOptions::mode):
//  * fixed: every view to width x height with the official R^3 rule (long side, centre crop to
//    multiples of the patch); a view of another aspect ratio is an error (the single-shape runs);
//  * buckets: the clip takes the bucket of `aspect_ratios` (width / height) nearest to its first
//    frame's native aspect ratio (in log ratio, so 2:1 and 1:2 are as far from 1:1);
//  * native: the clip keeps its first frame's own aspect ratio, rounded to the patch grid.
// A bucket's shape has the long side `long_side` (rounded down to a multiple of the patch) and the
// short side long_side / aspect rounded to the nearest multiple of the patch. Views are resized to
// cover the shape (scale max(W / w, H / h)) and centre-cropped to it (PreprocessView's target size).
#pragma once

#include <string>
#include <vector>

namespace rrr {

enum class ClipShapeMode { kFixed, kBuckets, kNative };

struct ClipShapeOptions {
  ClipShapeMode mode = ClipShapeMode::kFixed;
  int width = 518, height = 392;      // fixed mode
  int long_side = 518;                // buckets / native
  std::vector<double> aspect_ratios;  // buckets: width / height, each > 0
  int patch = 14;
};

ClipShapeMode ParseClipShapeMode(const std::string& name, const std::string& field);  // InputError naming `field`
const char* ClipShapeModeName(ClipShapeMode mode);

struct ViewShape {
  int width = 0, height = 0;
  bool operator==(const ViewShape& o) const { return width == o.width && height == o.height; }
  bool operator!=(const ViewShape& o) const { return !(*this == o); }
  bool operator<(const ViewShape& o) const { return width != o.width ? width < o.width : height < o.height; }
  std::string ToString() const { return std::to_string(width) + "x" + std::to_string(height); }
};

// The shape of aspect ratio `aspect` (width / height) with the given long side.
ViewShape AspectShape(double aspect, int long_side, int patch);

// The shape a clip whose first frame is native_width x native_height trains at.
ViewShape ClipShapeFor(int native_width, int native_height, const ClipShapeOptions& options);

}  // namespace rrr
