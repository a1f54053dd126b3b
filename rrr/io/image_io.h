// rrr/io/image_io: 8-bit and 16-bit PNG / JPEG files read and written through OpenCV, with
// validation, without OpenCV in the interface.
//
// Channel order is RGB everywhere in rrr (OpenCV's BGR stays inside image_io.cpp). Colour
// images read as 3-channel RGB (grey is replicated, alpha dropped); 16-bit images are single
// channel (depth PNGs: the unit conversion is the dataset reader's job). Files are decoded
// from memory so every error names the file: an unreadable or undecodable file, an
// unexpected bit depth (a 16-bit PNG where 8 bits were asked for is an error, not a silent
// down-conversion) or channel count is an InputError. Writes are atomic; PNG or JPEG is
// chosen by the extension (.png, .jpg / .jpeg); 16-bit is PNG only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rrr/io/pil_resize.h"  // Image8

namespace rrr {

// A 16-bit single-channel image, row-major.
struct Image16 {
  int width = 0, height = 0;
  std::vector<uint16_t> pixels;  // size width * height
};

// 8-bit colour image as RGB (3 channels).
Image8 ReadImageRgb8(const std::string& path);
// 8-bit single-channel image (masks); a colour file is an InputError.
Image8 ReadImageGray8(const std::string& path);
// 16-bit single-channel PNG.
Image16 ReadImage16(const std::string& path);

// Writes an RGB (3 channels) or grey (1 channel) 8-bit image as PNG or JPEG (quality 95).
void WriteImage8(const std::string& path, const Image8& image, int jpeg_quality = 95);
// Writes a 16-bit single-channel PNG.
void WriteImage16(const std::string& path, const Image16& image);

}  // namespace rrr
