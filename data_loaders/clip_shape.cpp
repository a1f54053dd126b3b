// data_loaders/clip_shape: see clip_shape.h.
#include "data_loaders/clip_shape.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rrr/core/error.h"

namespace rrr {

ClipShapeMode ParseClipShapeMode(const std::string& name, const std::string& field) {
  if (name == "fixed") return ClipShapeMode::kFixed;
  if (name == "buckets") return ClipShapeMode::kBuckets;
  if (name == "native") return ClipShapeMode::kNative;
  throw InputError("option", field, "unknown shape mode '" + name + "'", "fixed, buckets or native");
}

const char* ClipShapeModeName(ClipShapeMode mode) {
  switch (mode) {
    case ClipShapeMode::kBuckets: return "buckets";
    case ClipShapeMode::kNative: return "native";
    default: return "fixed";
  }
}

ViewShape AspectShape(double aspect, int long_side, int patch) {
  RRR_CHECK(aspect > 0 && long_side >= patch && patch >= 1) << "aspect " << aspect << ", long side " << long_side;
  const int longest = (long_side / patch) * patch;
  auto snap = [&](double side) { return std::max(patch, static_cast<int>(std::lround(side / patch)) * patch); };
  ViewShape shape;
  if (aspect >= 1.0) {
    shape.width = longest;
    shape.height = std::min(longest, snap(longest / aspect));
  } else {
    shape.height = longest;
    shape.width = std::min(longest, snap(longest * aspect));
  }
  return shape;
}

ViewShape ClipShapeFor(int native_width, int native_height, const ClipShapeOptions& options) {
  if (options.mode == ClipShapeMode::kFixed) return {options.width, options.height};
  RRR_CHECK(native_width > 0 && native_height > 0) << "native size " << native_width << "x" << native_height;
  const double aspect = static_cast<double>(native_width) / native_height;
  if (options.mode == ClipShapeMode::kNative) return AspectShape(aspect, options.long_side, options.patch);
  RRR_CHECK(!options.aspect_ratios.empty()) << "bucket mode without aspect ratios";
  double best = options.aspect_ratios.front(), best_distance = std::numeric_limits<double>::infinity();
  for (double candidate : options.aspect_ratios) {
    const double distance = std::abs(std::log(candidate / aspect));
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return AspectShape(best, options.long_side, options.patch);
}

}  // namespace rrr
