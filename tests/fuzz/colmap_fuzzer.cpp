// tests/fuzz/colmap_fuzzer: COLMAP sparse models (rrr/io/colmap_model.h). Built twice: with
// RRR_COLMAP_BINARY the input goes to the three binary parsers (cameras.bin, images.bin,
// points3D.bin), otherwise to the three text parsers; every parsed field is read, each image's pose
// is formed, and what the parsers promise is checked: a finite rotation, non-negative track ids.
#include "rrr/core/error.h"
#include "rrr/io/colmap_model.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

#if defined(RRR_COLMAP_BINARY)
constexpr bool kBinary = true;
#else
constexpr bool kBinary = false;
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = rrr::fuzz::Bytes(data, size);
  try {
    const auto cameras = kBinary ? rrr::ParseColmapCamerasBinary(bytes, "fuzz/cameras.bin")
                                 : rrr::ParseColmapCamerasText(bytes, "fuzz/cameras.txt");
    for (const auto& [id, c] : cameras) {
      rrr::fuzz::Touch(static_cast<double>(c.width + c.height) + c.model.size());
      for (double p : c.params) rrr::fuzz::Touch(p);
    }
  } catch (const rrr::InputError&) {
  }
  try {
    const auto images = kBinary ? rrr::ParseColmapImagesBinary(bytes, "fuzz/images.bin")
                                : rrr::ParseColmapImagesText(bytes, "fuzz/images.txt");
    for (const auto& [id, image] : images) {
      // Invariant of a parsed image: a quaternion that can be normalised (finite pose).
      if (!image.CamFromWorld().rotation().allFinite()) __builtin_trap();
      rrr::fuzz::Touch(image.CamFromWorld().translation().sum() + image.name.size());
      for (const auto& p : image.points2D) rrr::fuzz::Touch(p.x + p.y + static_cast<double>(p.point3D_id));
    }
  } catch (const rrr::InputError&) {
  }
  try {
    const auto points = kBinary ? rrr::ParseColmapPoints3DBinary(bytes, "fuzz/points3D.bin")
                                : rrr::ParseColmapPoints3DText(bytes, "fuzz/points3D.txt");
    for (const auto& [id, p] : points) {
      rrr::fuzz::Touch(p.xyz.sum() + p.error + p.rgb[0]);
      for (const auto& [image_id, index] : p.track) {
        if (image_id < 0 || index < 0) __builtin_trap();  // invariant: a track names a real image and point
        rrr::fuzz::Touch(static_cast<double>(image_id) + index);
      }
    }
  } catch (const rrr::InputError&) {
  }
  return 0;
}
